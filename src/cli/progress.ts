/**
 * Long work says where it is (issue 19): a progress line on stderr once a stage has run for a
 * second — "ccsubdiv: plan 40 %" — rewritten in place on a terminal, one line a second
 * elsewhere (logs, CI), nothing at all for work under a second.
 */
import type { ProgressCallback } from '../plan/plan.js';

const DELAY_MS = 1000;

export interface ProgressLine {
  /** The library's onProgress callback (buildPlan, compileDescent, the CPU tessellator). */
  report: ProgressCallback;
  /** Ends the line (a terminal's line is cleared). */
  done(): void;
}

export function progressLine(stream: NodeJS.WriteStream = process.stderr, now: () => number = () => performance.now()): ProgressLine {
  const tty = stream.isTTY === true;
  let stage = '';
  let started = 0;
  let lastPrint = 0;
  let shown = false;
  return {
    report(s, fraction) {
      const t = now();
      if (s !== stage) {
        stage = s;
        started = t;
        lastPrint = 0;
      }
      if (t - started < DELAY_MS) return;
      if (!tty && t - lastPrint < DELAY_MS && fraction < 1) return;
      if (!tty && lastPrint === 0 && fraction >= 1) return; // finished before its first line was due
      lastPrint = t;
      const text = `ccsubdiv: ${s} ${Math.floor(100 * Math.min(1, Math.max(0, fraction)))} %`;
      if (tty) {
        stream.write(`\r${text}\x1b[K`);
        shown = true;
      } else stream.write(`${text}\n`);
    },
    done() {
      if (tty && shown) stream.write('\r\x1b[K');
      shown = false;
    },
  };
}
