/**
 * The prefix-sum chain (shaders/scan.wgsl): an in-place exclusive prefix sum over vec2<u32>
 * counts, in levels of 1024-element blocks until one block holds everything. The uniform
 * pass scans its per-face counts, the adaptive pass its per-face and per-edge counts.
 */
import { type GpuResources, grid } from './dispatch.js';
import { SCAN_UNIFORM, packStruct } from './layout.js';
import { scanWgsl } from './shaders/generated.js';

/** Elements one workgroup of scan.wgsl scans (256 threads × 4). */
const SCAN_BLOCK = 1024;

/** The levels of one prefix sum: per level its element count, block sums and uniform, and its two bind groups. */
export interface ScanChain {
  levels: { count: number; sums: GPUBuffer; uniform: GPUBuffer }[];
  bindGroups: GPUBindGroup[];
}

export class PrefixSum {
  private readonly blocksPipeline: GPUComputePipeline;
  private readonly addPipeline: GPUComputePipeline;

  constructor(private readonly res: GpuResources) {
    const device = res.device;
    const module = device.createShaderModule({ label: 'ccsubdiv scan', code: scanWgsl });
    const pipeline = (label: string, entryPoint: string) =>
      device.createComputePipeline({ label: `ccsubdiv ${label}`, layout: 'auto', compute: { module, entryPoint } });
    this.blocksPipeline = pipeline('scan blocks', 'scanBlocks');
    this.addPipeline = pipeline('scan add', 'addBlockSums');
  }

  /** A chain over `count` vec2<u32> of `data`: levels of block sums until one block holds everything. */
  chain(data: GPUBuffer, count: number): ScanChain {
    const chain: ScanChain = { levels: [], bindGroups: [] };
    for (;;) {
      const blocks = Math.ceil(count / SCAN_BLOCK);
      const sums = this.res.createBuffer('scan block sums', 8 * blocks, GPUBufferUsage.STORAGE);
      const uniform = this.res.createBuffer('scan uniform', 16, GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST);
      const settings = new ArrayBuffer(16);
      packStruct(SCAN_UNIFORM, { count }, settings);
      this.res.device.queue.writeBuffer(uniform, 0, settings);
      chain.levels.push({ count, sums, uniform });
      const entries = (layout: GPUBindGroupLayout) =>
        this.res.device.createBindGroup({
          layout,
          entries: [
            { binding: 0, resource: { buffer: uniform } },
            { binding: 1, resource: { buffer: data } },
            { binding: 2, resource: { buffer: sums } },
          ],
        });
      chain.bindGroups.push(entries(this.blocksPipeline.getBindGroupLayout(0)), entries(this.addPipeline.getBindGroupLayout(0)));
      if (blocks === 1) return chain;
      data = sums;
      count = blocks;
    }
  }

  /**
   * Records the chain's dispatches into `pass` (which then needs its own bind group again); with
   * `indirect`, dispatch k reads its grid from `indirect.buffer` at byte `indirect.offset + 12k`
   * (the grids `grids` gives, or zeros: adaptivePass.ts's second count round).
   */
  encode(pass: GPUComputePassEncoder, chain: ScanChain, indirect?: { buffer: GPUBuffer; offset: number }): void {
    const n = chain.levels.length;
    const grids = this.grids(chain);
    let k = 0;
    const dispatch = () => {
      if (indirect) pass.dispatchWorkgroupsIndirect(indirect.buffer, indirect.offset + 12 * k);
      else pass.dispatchWorkgroups(...grids[k]!);
      k++;
    };
    for (let l = 0; l < n; l++) {
      pass.setPipeline(this.blocksPipeline);
      pass.setBindGroup(0, chain.bindGroups[2 * l]!);
      dispatch();
    }
    for (let l = n - 2; l >= 0; l--) {
      pass.setPipeline(this.addPipeline);
      pass.setBindGroup(0, chain.bindGroups[2 * l + 1]!);
      dispatch();
    }
  }

  /** The grids of the chain's dispatches, in the order `encode` records them (2L − 1 of them). */
  grids(chain: ScanChain): [number, number][] {
    const n = chain.levels.length;
    const blocks = (l: number) => grid(Math.ceil(chain.levels[l]!.count / SCAN_BLOCK));
    return [...chain.levels.map((_, l) => blocks(l)), ...Array.from({ length: n - 1 }, (_, i) => blocks(n - 2 - i))];
  }
}

/** The buffers of a chain (for destroy and bufferBytes). */
export function scanBuffers(chain: ScanChain | undefined): GPUBuffer[] {
  return (chain?.levels ?? []).flatMap((l) => [l.sums, l.uniform]);
}
