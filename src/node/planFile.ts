/** `.ccplan` files in Node: loadPlan / serializePlan (src/plan/planFile.ts) over the file helpers. */
import { type BakedPlan, loadPlan, serializePlan } from '../plan/planFile.js';
import { type WriteOptions, readBinaryFile, writeTextFile } from './files.js';

/** Reads a `.ccplan` file; errors (missing, damaged, other version) name the file. */
export function readPlanFile(path: string): BakedPlan {
  return loadPlan(readBinaryFile(path), { file: path });
}

/** Writes a baked plan as a `.ccplan` file (never over an existing file without `force`). */
export function writePlanFile(path: string, baked: BakedPlan, opts: WriteOptions = {}): void {
  writeTextFile(path, serializePlan(baked), opts);
}
