/** Types of scripts/wgsl.mjs (imported by the Vite and vitest configs and test/gpu/layout.test.ts). */
export declare const SHADER_DIR: string;
export declare const LAYOUT_SOURCE: string;
export declare const LAYOUT_INCLUDE: string;
export declare function constName(file: string): string;
export declare const LAYOUT_MODULES: string[];
export declare function loadTsModule(file: string, allowed?: string[]): Record<string, unknown>;
export declare function layoutWgsl(layout?: Record<string, unknown>): string;
export declare function resolveIncludes(file: string, sources: Map<string, string>, layout: string, seen?: Set<string>): string;
export declare function shaderSources(): Map<string, string>;
export declare function generateWgsl(): boolean;
