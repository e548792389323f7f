/**
 * The fast CPU tessellator on one thread (browsers and Node alike): a cage's limit surface
 * through the compiled plan the GPU uses (FastSurface), uniform or adaptive, as the layout of
 * tess/uniform.ts and tess/adaptive.ts — the same indices as the GPU's output and the CPU
 * mirrors', positions and normals in float64 (the GPU's to float32 rounding). Design and
 * figures: docs/cpu.md. On every core in Node: `CpuThreads` (ccsubdiv/node, src/node/cpuThreads.ts).
 */
import { type Descent, compileDescent } from '../plan/descent.js';
import type { Plan, ProgressCallback } from '../plan/plan.js';
import type { AdaptiveFactors } from '../tess/adaptive.js';
import { type AdaptiveSettings, adaptiveFactors } from '../tess/factors.js';
import { type NormalCage, type NormalTessellation, normalCage } from '../tess/hardEdges.js';
import { type TessLayout, type Tessellation, tessLayout } from '../tess/uniform.js';
import { FastSurface } from './surface.js';
import {
  AdaptiveJobs,
  type TessJob,
  type TessOutput,
  allocateOutput,
  faceChunks,
  uniformJob,
  writeFaces,
  writeNormals,
} from './tessellate.js';

export interface CpuTessellateOptions {
  /** Called as the faces are written ('tessellate', 0 … 1). */
  onProgress?: ProgressCallback;
  /**
   * Arrays to write the output into — typically the previous frame's result: each one long
   * enough is reused (the result is a view of its first elements, and what it held is
   * overwritten), any other is allocated anew. A renderer's frame then allocates no output and
   * leaves the garbage collector nothing to collect. On several threads (CpuThreads,
   * CpuWorkers) only arrays over a SharedArrayBuffer are reused (the pool's own outputs are).
   */
  into?: Partial<TessOutput>;
}

export class CpuTessellator {
  private readonly fast: FastSurface;
  readonly layout: TessLayout;
  private normalCage: NormalCage | undefined;
  private normalLayout: TessLayout | undefined;
  private lastUniform: Extract<TessJob, { kind: 'uniform' }> | undefined;
  private readonly adaptiveJobs: AdaptiveJobs;

  /**
   * `descent`: the plan's compiled descent (compiled here when left out — once per topology;
   * a GpuSurface's SurfacePlan has one). `cagePositions`: x, y, z per cage vertex.
   */
  constructor(
    readonly plan: Plan,
    cagePositions: Float64Array,
    descent?: Descent,
  ) {
    this.fast = new FastSurface(plan, descent ?? compileDescent(plan), cagePositions);
    this.layout = tessLayout(plan, plan.base);
    this.adaptiveJobs = new AdaptiveJobs(plan.base, this.layout);
  }

  /** The fast surface over the current cage (its ring iteration complete). */
  get surface(): FastSurface {
    this.fast.completeRings();
    return this.fast;
  }

  get descent(): Descent {
    return this.fast.descent;
  }

  /**
   * New cage positions (same topology): the subdivision pass once, in float64 — its ring
   * iteration as deep as the next output reads (a uniform grid at K: gridRingSteps, as the GPU).
   */
  setCage(cagePositions: Float64Array): void {
    this.fast.setPlanPoints(cagePositions);
  }

  /** K × K per quad ptex face (K/2 for the ptex faces of triangles and n-gons): tessellateUniform's output. */
  uniform(segments: number, opts: CpuTessellateOptions = {}): Tessellation {
    // The offsets depend on K alone (the topology is fixed): kept for the next frame at the same K.
    if (this.lastUniform?.K !== segments) this.lastUniform = uniformJob(this.plan.base, this.layout, segments);
    this.fast.completeRings(this.fast.uniformRingSteps(segments));
    return this.run(this.lastUniform, opts);
  }

  /** The adaptive factor pass (tess/factors.ts adaptiveFactors) over this surface. */
  factors(settings: AdaptiveSettings): AdaptiveFactors {
    return adaptiveFactors(this.plan, this.plan.base, this.layout, this.surface, settings);
  }

  /**
   * The normals of `uniform(segments)` (`{ segments }`) or `adaptive(factors)` (`{ factors }`)
   * split along hard edges (tess/hardEdges.ts: the normal cage's layout over this surface, on
   * this thread): a normal index per triangle corner.
   */
  splitNormals(job: { segments: number } | { factors: AdaptiveFactors }): NormalTessellation {
    this.normalCage ??= normalCage(this.plan.base);
    this.normalLayout ??= tessLayout(this.plan, this.normalCage.level);
    return writeNormals(this.surface, this.plan, this.normalCage, this.normalLayout, job);
  }

  /** Adaptive output for these factors: tessellateAdaptive's output. */
  adaptive(factors: AdaptiveFactors, opts: CpuTessellateOptions = {}): Tessellation {
    const job = this.adaptiveJobs.get(factors);
    this.fast.completeRings(this.fast.adaptiveRingSteps(factors));
    return this.run(job, opts);
  }

  private run(job: TessJob, opts: CpuTessellateOptions): Tessellation {
    const out = allocateOutput(job, false, opts.into);
    const nF = this.plan.base.numFaces;
    // Chunks only to report progress between them (the bytes do not depend on them).
    const bounds = opts.onProgress ? faceChunks(job, nF, 20) : [0, nF];
    for (let c = 0; c + 1 < bounds.length; c++) {
      writeFaces(this.fast, this.plan, this.plan.base, this.layout, job, bounds[c]!, bounds[c + 1]!, out);
      opts.onProgress?.('tessellate', bounds[c + 1]! / nF);
    }
    return out;
  }
}
