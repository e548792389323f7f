/** The `--size WxH` parser of src/node/renderPng.ts (the rendering itself: test/gpu/render.test.ts). */
import { describe, expect, it } from 'vitest';
import { parseSize } from '../../src/node/renderPng.js';
import { thrown } from '../helpers.js';

describe('parseSize', () => {
  it('reads WxH', () => {
    expect(parseSize('800x600')).toEqual({ width: 800, height: 600 });
    expect(parseSize(' 96×72 ')).toEqual({ width: 96, height: 72 });
  });
  it('names the bad value', () => {
    for (const s of ['800', '0x10', '10x', 'axb', '-5x5', '20000x10', '1.5x2']) {
      const e = thrown(() => parseSize(s));
      expect(e.kind).toBe('option');
      expect(e.message).toContain(`'${s}'`);
    }
  });
});
