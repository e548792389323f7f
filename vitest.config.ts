import { defineConfig } from 'vitest/config';

export default defineConfig({
  test: {
    include: ['test/**/*.test.ts'],
    // CI machines are small and shared: unit tests get a minute, the conformance tests set their own.
    testTimeout: 60_000,
  },
});
