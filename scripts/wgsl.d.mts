/** Types of scripts/wgsl.mjs (imported by the Vite and vitest configs). */
export declare const SHADER_DIR: string;
export declare function constName(file: string): string;
export declare function generateWgsl(): boolean;
