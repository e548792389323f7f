/** Types of scripts/chromium.mjs. */
import type { BrowserContext, BrowserContextOptions, Page } from 'playwright-core';
export declare const CHROMIUM: string;
export declare const CHROMIUM_ARGS: string[];
export declare function launchChromium(
  options?: BrowserContextOptions,
): Promise<{ context: BrowserContext; page: Page; close: () => Promise<void> }>;
