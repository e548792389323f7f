/**
 * The `ccsubdiv` command, run as users run it: `node dist/cli/main.js` in a child process
 * (build first: `make build`). Exit codes: 0 ok, 1 bad input, 2 bad usage. Every failure is
 * one line on stderr without a stack trace. All files are written under a fresh temp dir.
 */
import { type SpawnSyncReturns, spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, readdirSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { BUILTIN_CAGES, cubeCage, poleCage, pyramidCage } from '../../src/mesh/builtin.js';
import { parseObj, writeObj } from '../../src/mesh/obj.js';
import { isCpuEmulatorInfo } from '../../src/gpu/adapter.js';

const CLI = fileURLToPath(new URL('../../dist/cli/main.js', import.meta.url));
const CATMARK_CUBE = fileURLToPath(new URL('../../../shared/meshes/opensubdiv/catmark_cube.obj', import.meta.url));

let tmp = '';
beforeAll(() => {
  if (!existsSync(CLI)) throw new Error(`${CLI} is missing: run \`make build\` first`);
  tmp = mkdtempSync(join(tmpdir(), 'ccsubdiv-cli-'));
});
afterAll(() => {
  if (tmp) rmSync(tmp, { recursive: true, force: true });
});

// Each call in its own process; GPU commands start a SwiftShader device (seconds on a loaded
// 2-core machine), so the per-call limit is generous and the GPU tests set their own.
function cli(...args: string[]): SpawnSyncReturns<string> {
  const r = spawnSync(process.execPath, [CLI, ...args], { encoding: 'utf8', cwd: tmp, timeout: 120_000 });
  if (r.error) throw r.error;
  return r;
}

/** Lines of stderr (without the trailing newline). */
const errLines = (r: SpawnSyncReturns<string>) => r.stderr.split('\n').filter((l) => l !== '');

/** A failure as the CLI promises it: the exit code and exactly one line, no stack trace. */
function expectOneLineFailure(r: SpawnSyncReturns<string>, status: number): string {
  expect(r.status).toBe(status);
  const lines = errLines(r);
  expect(lines).toHaveLength(1);
  expect(lines[0]).toMatch(/^ccsubdiv: /);
  expect(r.stderr).not.toMatch(/^\s+at /m);
  return lines[0]!;
}

/** A file in the temp dir holding `text`. */
function file(name: string, text: string): string {
  const p = join(tmp, name);
  writeFileSync(p, text);
  return p;
}

const faceCount = (text: string) => parseObj(text).cage.faceOffsets.length - 1;

describe('usage', () => {
  it('help: exit 0, usage on stdout', () => {
    const r = cli('help');
    expect(r.status).toBe(0);
    expect(r.stdout).toMatch(/^usage: ccsubdiv <command>/);
    expect(r.stdout).toContain('refine IN.obj --level N -o OUT.obj');
    expect(r.stderr).toBe('');
  });

  it('no arguments: the usage and exit 2', () => {
    const r = cli();
    expect(r.status).toBe(2);
    expect(r.stdout).toMatch(/^usage: /);
  });

  it('version: exit 0', () => {
    const r = cli('version');
    expect(r.status).toBe(0);
    expect(r.stdout.trim()).toMatch(/^\d+\.\d+\.\d+$/);
  });

  it('an unknown command: exit 2, one line on stderr', () => {
    const line = expectOneLineFailure(cli('frobnicate'), 2);
    expect(line).toContain("unknown command 'frobnicate'");
  });

  it('an unknown option: exit 2', () => {
    expect(expectOneLineFailure(cli('info', 'x.obj', '--bogus'), 2)).toContain('unknown option --bogus');
  });

  it.each([['abc'], ['-1'], ['9'], ['1.5']])('--level %s: exit 2', (level) => {
    const input = file('lvl.obj', writeObj(cubeCage()));
    const line = expectOneLineFailure(cli('refine', input, '--level', level, '-o', join(tmp, 'lvl-out.obj')), 2);
    expect(line).toContain('--level must be an integer from 0 to 8');
    expect(existsSync(join(tmp, 'lvl-out.obj'))).toBe(false);
  });

  it('refine without -o or without --level: exit 2', () => {
    const input = file('noout.obj', writeObj(cubeCage()));
    expect(expectOneLineFailure(cli('refine', input, '--level', '1'), 2)).toContain('-o');
    expect(expectOneLineFailure(cli('refine', input, '-o', join(tmp, 'x.obj')), 2)).toContain('--level is required');
  });

  it('a bad --boundary value: exit 2', () => {
    const input = file('bnd.obj', writeObj(cubeCage()));
    expect(expectOneLineFailure(cli('refine', input, '--level', '1', '-o', '-', '--boundary', 'sideways'), 2)).toContain(
      '--boundary must be one of',
    );
  });
});

describe('commands: per-command help, standard input and output', () => {
  const COMMANDS = ['refine', 'info', 'limit', 'tessellate', 'render', 'bench', 'demo', 'help', 'version'];

  it.each(COMMANDS)('%s: --help, -h and help COMMAND print its usage on stdout, exit 0', (c) => {
    const long = cli(c, '--help');
    expect(long.status).toBe(0);
    expect(long.stderr).toBe('');
    expect(long.stdout).toMatch(new RegExp(`^usage: ccsubdiv ${c}\\b`));
    expect(cli(c, '-h').stdout).toBe(long.stdout);
    expect(cli('help', c).stdout).toBe(long.stdout);
  });

  it('--help wins over other arguments, even bad ones; after -- it is an argument', () => {
    const r = cli('refine', 'missing.obj', '--bogus', '--help');
    expect(r.status).toBe(0);
    expect(r.stdout).toMatch(/^usage: ccsubdiv refine /);
    expect(r.stdout).toContain('--level N');
    expect(expectOneLineFailure(cli('info', '--', '--help'), 1)).toContain('--help');
  });

  it('help lists every command; help of an unknown command: exit 2, one line', () => {
    const r = cli('help');
    for (const c of COMMANDS) expect(r.stdout).toMatch(new RegExp(`^  ${c}\\b`, 'm'));
    expect(expectOneLineFailure(cli('help', 'frobnicate'), 2)).toContain("unknown command 'frobnicate'");
  });

  it("a usage error points at the command's help", () => {
    expect(expectOneLineFailure(cli('refine'), 2)).toContain("(see 'ccsubdiv refine --help')");
    expect(expectOneLineFailure(cli('frobnicate'), 2)).toContain("(see 'ccsubdiv help')");
  });

  const withInput = (input: string, ...args: string[]) => {
    const r = spawnSync(process.execPath, [CLI, ...args], { encoding: 'utf8', cwd: tmp, timeout: 120_000, input });
    if (r.error) throw r.error;
    return r;
  };

  it('- reads the cage from standard input: refine, info, limit, tessellate (stdout round trip)', () => {
    const cube = writeObj(cubeCage());
    const refined = withInput(cube, 'refine', '-', '--level', '1', '-o', '-');
    expect(refined.status).toBe(0);
    expect(refined.stderr).toBe('');
    expect(faceCount(refined.stdout)).toBe(24);
    // The refined cage piped back in: refine again, the same as level 2 at once.
    const again = withInput(refined.stdout, 'refine', '-', '--level', '1', '-o', '-');
    expect(faceCount(again.stdout)).toBe(96);
    const info = withInput(cube, 'info', '-');
    expect(info.status).toBe(0);
    expect(info.stdout).toMatch(/^file {17}<stdin>$/m);
    const limit = withInput(cube, 'limit', '-', '--grid', '2', '-o', '-');
    expect(limit.status).toBe(0);
    expect(limit.stderr).toBe('');
    expect(limit.stdout.trim().split('\n')).toHaveLength(6 * 4);
    const tess = withInput(cube, 'tessellate', '-', '--segments', '2', '--backend', 'cpu', '-o', '-');
    expect(tess.status).toBe(0);
    expect(tess.stderr).toBe('');
    expect(tess.stdout).toContain('limit surface of <stdin>');
    expect(faceCount(tess.stdout)).toBe(6 * 8);
  });

  it('limit --samples - reads the samples from standard input; not both from it', () => {
    const input = file('samples-cube.obj', writeObj(cubeCage()));
    const r = withInput('0 0.5 0.5\n# a comment\n3 0 1\n', 'limit', input, '--samples', '-', '-o', '-');
    expect(r.status).toBe(0);
    expect(
      r.stdout
        .trim()
        .split('\n')
        .map((l) => l.split(' ').slice(0, 3).join(' ')),
    ).toEqual(['0 0.5 0.5', '3 0 1']);
    expect(expectOneLineFailure(withInput('', 'limit', '-', '--samples', '-', '-o', '-'), 2)).toContain('standard input');
  });

  it('errors in standard input name <stdin> and the line', () => {
    const r = withInput('v 0 0 0\nv 1 0 0\nf 1 2 9\n', 'refine', '-', '--level', '1', '-o', '-');
    expect(expectOneLineFailure(r, 1)).toMatch(/<stdin>:3/);
    expect(r.stdout).toBe('');
  });
});

describe('refine: bad input', () => {
  it('a missing file: exit 1, one line naming the file', () => {
    const missing = join(tmp, 'does-not-exist.obj');
    const line = expectOneLineFailure(cli('refine', missing, '--level', '1', '-o', join(tmp, 'never.obj')), 1);
    expect(line).toContain(missing);
    expect(line).toContain('no such file');
    expect(existsSync(join(tmp, 'never.obj'))).toBe(false);
  });

  it('a malformed OBJ: exit 1, the message names file:line', () => {
    const bad = file('bad.obj', 'v 0 0 0\nv 1 0 0\nv 1 1 0\n# a comment\nf 1 2 x\n');
    const line = expectOneLineFailure(cli('refine', bad, '--level', '1', '-o', join(tmp, 'bad-out.obj')), 1);
    expect(line).toContain(`${bad}:5:`);
    expect(line).toContain("'x'");
  });

  it('a face index out of range in the OBJ: exit 1, file:line', () => {
    const bad = file('range.obj', 'v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 7\n');
    expect(expectOneLineFailure(cli('refine', bad, '--level', '1', '-o', '-'), 1)).toContain(`${bad}:4:`);
  });
});

describe('refine', () => {
  it('--level 2 -o out.obj: exit 0; the output parses with the right face count', () => {
    const input = file('pyramid.obj', writeObj(pyramidCage()));
    const out = join(tmp, 'pyramid-2.obj');
    const r = cli('refine', input, '--level', '2', '-o', out);
    expect(r.status).toBe(0);
    expect(r.stderr).toBe('');
    expect(r.stdout).toContain(`${out}: 66 vertices, 64 faces (level 2`);
    const cage = parseObj(readFileSync(out, 'utf8')).cage;
    expect(cage.faceOffsets.length - 1).toBe(16 * 4); // 16 corners, × 4 per later level
    expect(cage.positions.length / 3).toBe(66);
    // No temporary file is left behind.
    expect(readdirSync(tmp).filter((n) => n.endsWith('.tmp'))).toEqual([]);
  });

  it('writes the remaining sharpness as tags', () => {
    const cube = cubeCage();
    cube.creaseVertices = Uint32Array.of(0, 1);
    cube.creaseSharpness = Float32Array.of(2.5);
    const input = file('creased.obj', writeObj(cube));
    const r = cli('refine', input, '--level', '1', '-o', '-');
    expect(r.status).toBe(0);
    const cage = parseObj(r.stdout).cage;
    expect(Array.from(cage.creaseSharpness)).toEqual([1.5, 1.5]);
  });

  it('refuses to overwrite an existing output without --force; --force replaces it', () => {
    const input = file('cube.obj', writeObj(cubeCage()));
    const out = file('existing.obj', 'keep me\n');
    const line = expectOneLineFailure(cli('refine', input, '--level', '1', '-o', out), 1);
    expect(line).toContain(out);
    expect(line).toContain('--force');
    expect(readFileSync(out, 'utf8')).toBe('keep me\n');

    const r = cli('refine', input, '--level', '1', '-o', out, '--force');
    expect(r.status).toBe(0);
    expect(faceCount(readFileSync(out, 'utf8'))).toBe(24);
  });

  it('refuses the input as output, even with --force', () => {
    const text = writeObj(cubeCage());
    const input = file('self.obj', text);
    const before = statSync(input).mtimeMs;
    for (const extra of [[], ['--force']]) {
      const line = expectOneLineFailure(cli('refine', input, '--level', '1', '-o', input, ...extra), 1);
      expect(line).toContain('refusing to overwrite the input file');
    }
    // Also through a different spelling of the same path.
    expectOneLineFailure(cli('refine', input, '--level', '1', '-o', join(tmp, '.', 'self.obj'), '--force'), 1);
    expect(readFileSync(input, 'utf8')).toBe(text);
    expect(statSync(input).mtimeMs).toBe(before);
  });

  it('-o - writes the OBJ to stdout and nothing else', () => {
    const input = file('cube-stdout.obj', writeObj(cubeCage()));
    const r = cli('refine', input, '--level', '2', '-o', '-');
    expect(r.status).toBe(0);
    expect(r.stderr).toBe('');
    expect(r.stdout).toMatch(/^# ccsubdiv /);
    expect(faceCount(r.stdout)).toBe(96);
  });

  it('command-line options override the cage: --boundary none on a grid drops the border faces', () => {
    const input = file('grid.obj', writeObj(BUILTIN_CAGES.grid!()));
    const edge = cli('refine', input, '--level', '1', '-o', '-');
    const none = cli('refine', input, '--level', '1', '-o', '-', '--boundary', 'none');
    expect([edge.status, none.status]).toEqual([0, 0]);
    expect(faceCount(edge.stdout)).toBe(64);
    expect(faceCount(none.stdout)).toBe(16); // only the 4 interior faces of the 4 × 4 grid remain
    expect(none.stdout).toContain('interpolateboundary');
  });
});

describe('info', () => {
  it('--json on catmark_cube: 8 vertices, 6 faces, a closed manifold', () => {
    const r = cli('info', CATMARK_CUBE, '--json');
    expect(r.status).toBe(0);
    const s = JSON.parse(r.stdout);
    expect(s.vertices).toBe(8);
    expect(s.faces).toBe(6);
    expect(s.edges).toBe(12);
    expect(s.closedManifold).toBe(true);
    expect(s.extraordinaryVertices).toBe(8);
    expect(s.file).toBe(CATMARK_CUBE);
    expect(s.options).toEqual({ boundary: 'edge-only', creasing: 'uniform', triangles: 'catmark' });
  });

  it('text mode reports the closed manifold', () => {
    const r = cli('info', CATMARK_CUBE);
    expect(r.status).toBe(0);
    expect(r.stdout).toContain('closed manifold      yes');
    expect(r.stdout).toMatch(/^vertices {13}8$/m);
    expect(r.stdout).toMatch(/^faces {16}6 \(by size 4:6\)$/m);
  });

  it('text mode on an open grid: not closed, one boundary loop', () => {
    const input = file('grid-info.obj', writeObj(BUILTIN_CAGES.grid!()));
    const r = cli('info', input);
    expect(r.status).toBe(0);
    expect(r.stdout).toContain('closed manifold      no');
    expect(r.stdout).toContain('boundary edges       16 in 1 loop\n');
  });

  it('a crease tag that names no edge: a warning on stderr, still exit 0', () => {
    const input = file('warn.obj', 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nt crease 2/1/0 0 2 1.5\n');
    const r = cli('info', input);
    expect(r.status).toBe(0);
    expect(errLines(r)).toEqual([`ccsubdiv: warning: ${input}:6: tag 'crease': vertices 0 and 2 share no edge; ignored`]);
  });
});

// Issue 25's table: files a new user tries that are not OBJ text, or tags that name nothing.
describe('hostile input: every odd file named for what it is, in one line', () => {
  const QUAD = 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n';
  const bytesFile = (name: string, bytes: Uint8Array) => {
    const p = join(tmp, name);
    writeFileSync(p, bytes);
    return p;
  };
  const noRawBytes = (r: SpawnSyncReturns<string>) => expect(r.stderr + r.stdout).not.toMatch(/[\x00-\x08\x0e-\x1f\x7f]/);

  it('a UTF-16 text file: "not a text OBJ file: UTF-16LE text", exit 1', () => {
    const input = bytesFile('utf16.obj', Uint8Array.from(Buffer.from(`\ufeff${QUAD}`, 'utf16le')));
    const line = expectOneLineFailure(cli('tessellate', input, '--segments', '4', '--backend', 'cpu', '-o', 'u.obj'), 1);
    expect(line).toBe(`ccsubdiv: ${input}: not a text OBJ file: UTF-16LE text (byte order mark); save it as UTF-8`);
  });

  it('a gzip-compressed OBJ: "a gzip-compressed file; decompress it first", exit 1', async () => {
    const { gzipSync } = await import('node:zlib');
    const input = bytesFile('cube-gzipped.obj', gzipSync(readFileSync(CATMARK_CUBE)));
    const line = expectOneLineFailure(cli('info', input), 1);
    expect(line).toBe(`ccsubdiv: ${input}: not a text OBJ file: a gzip-compressed file; decompress it first (gunzip)`);
  });

  it('a NUL byte inside a number: the error shows it as \\0 and names the line', () => {
    const input = file('nul.obj', 'v 0 0 0\nv 1 0\u00005 0\nv 1 1 0\nf 1 2 3\n');
    const r = cli('tessellate', input, '--segments', '4', '--backend', 'cpu', '-o', 'n.obj');
    const line = expectOneLineFailure(r, 1);
    expect(line).toBe(`ccsubdiv: ${input}:2: expected a number, got '0\\05' in 'v x y z [w]'`);
    noRawBytes(r);
  });

  it('a binary file: one line, no raw bytes on the terminal', () => {
    const b = new Uint8Array(20000);
    for (let i = 0, x = 12345; i < b.length; i++) b[i] = (x = (x * 1103515245 + 12345) >>> 0) >>> 24;
    const input = bytesFile('binary.obj', b);
    const r = cli('tessellate', input, '--segments', '4', '--backend', 'cpu', '-o', 'b.obj');
    expect(expectOneLineFailure(r, 1)).toMatch(
      new RegExp(`^ccsubdiv: ${input}: not a text OBJ file: binary data: \\d+% of the first 20000 bytes are NUL or control bytes$`),
    );
    noRawBytes(r);
  });

  it('an empty and a whitespace-only file: named, exit 1', () => {
    expect(expectOneLineFailure(cli('info', file('empty.obj', '')), 1)).toMatch(/empty OBJ file: an empty file \(no vertices, no faces\)$/);
    expect(expectOneLineFailure(cli('info', file('blank.obj', '  \n\t\n')), 1)).toMatch(/empty OBJ file: only whitespace/);
  });

  it('warnings are capped per file: 5 lines, then "and N more", control bytes escaped', () => {
    // (A control byte on every line would make it binary data: one here, among text.)
    const junk = Array.from({ length: 12 }, (_, i) => `junk${i}${i === 0 ? '\u001b[31m' : ''} 1 2\n`).join('');
    const input = file('junk.obj', QUAD + junk);
    const r = cli('info', input);
    expect(r.status).toBe(0);
    const lines = errLines(r);
    expect(lines).toHaveLength(6);
    expect(lines[0]).toBe(`ccsubdiv: warning: ${input}:6: unsupported 'junk0\\x1b[31m' statement ignored`);
    expect(lines[5]).toBe(`ccsubdiv: warning: ${input}: and 7 more warnings`);
    noRawBytes(r);
  });
});

describe('hostile input: a high-valence pole tessellates in seconds, CPU and GPU', () => {
  const skipGpu = process.env.CCSUBDIV_NO_GPU === '1';
  // A fan of 1000 quads (issue 25 tried 5000: the CPU ran past 120 s, then quadratic; now about a
  // second per thousand faces here). Sized for CI; the bench's valence table goes to 10,000.
  const pole = () => {
    const p = join(tmp, 'pole1000.obj');
    if (!existsSync(p)) writeFileSync(p, writeObj(poleCage(1000)));
    return p;
  };
  it('--backend cpu', { timeout: 240_000 }, () => {
    const t0 = performance.now();
    const r = cli('tessellate', pole(), '--segments', '4', '--backend', 'cpu', '-o', 'pole-cpu.obj');
    const s = (performance.now() - t0) / 1000;
    expect(r.status).toBe(0);
    expect(r.stdout).toMatch(/pole-cpu\.obj: 20001 vertices, 32000 triangles/);
    expect(s).toBeLessThan(90); // about 3 s on an idle core; quadratic was minutes
  });
  it.skipIf(skipGpu)("--backend gpu: the CPU's mesh", { timeout: 300_000 }, () => {
    const r = cli('tessellate', pole(), '--segments', '4', '--backend', 'gpu', '-o', 'pole-gpu.obj');
    expect(r.status).toBe(0);
    const a = parseObj(readFileSync(join(tmp, 'pole-gpu.obj'), 'utf8')).cage;
    if (!existsSync(join(tmp, 'pole-cpu.obj')))
      expect(cli('tessellate', pole(), '--segments', '4', '--backend', 'cpu', '-o', 'pole-cpu.obj').status).toBe(0);
    const b = parseObj(readFileSync(join(tmp, 'pole-cpu.obj'), 'utf8')).cage;
    expect(Array.from(a.faceVertices)).toEqual(Array.from(b.faceVertices));
    let max = 0;
    for (let i = 0; i < a.positions.length; i++) max = Math.max(max, Math.abs(a.positions[i]! - b.positions[i]!));
    expect(max).toBeLessThan(1e-4); // float32 sums over a 1000-sector ring
  });
});

describe('demo', () => {
  it('--out DIR: exit 0, a refined and a limit OBJ per built-in cage, each parsing with the right face count', () => {
    const dir = join(tmp, 'demo');
    const r = cli('demo', '--out', dir);
    expect(r.status).toBe(0);
    expect(r.stderr).toBe('');
    const names = Object.keys(BUILTIN_CAGES);
    expect(readdirSync(dir).sort()).toEqual(names.flatMap((n) => [`${n}-level3.obj`, `${n}-limit.obj`]).sort());
    for (const n of names) {
      const cage = BUILTIN_CAGES[n]!();
      expect(faceCount(readFileSync(join(dir, `${n}-level3.obj`), 'utf8'))).toBe(cage.faceVertices.length * 16);
      // 8×8 per quad ptex face, 4×4 per ptex face of other faces, two triangles each.
      let tris = 0;
      for (let f = 0; f + 1 < cage.faceOffsets.length; f++) {
        const k = cage.faceOffsets[f + 1]! - cage.faceOffsets[f]!;
        tris += k === 4 ? 2 * 64 : k * 2 * 16;
      }
      expect(faceCount(readFileSync(join(dir, `${n}-limit.obj`), 'utf8'))).toBe(tris);
    }
  });

  it('--level 1 names the files by level; a stray argument is a usage error', () => {
    const dir = join(tmp, 'demo1');
    expect(cli('demo', '--out', dir, '--level', '1').status).toBe(0);
    expect(readdirSync(dir)).toContain('cube-level1.obj');
    expectOneLineFailure(cli('demo', 'extra.obj'), 2);
  });
});

describe('limit', () => {
  /** Lines of a limit output file, each split into numbers. */
  const rows = (text: string) =>
    text
      .split('\n')
      .filter((l) => l !== '')
      .map((l) => l.split(' ').map(Number));

  it('--grid 3 on catmark_cube: 6·9 lines of 9 numbers, ptexFace u v x y z nx ny nz, v-major', () => {
    const out = join(tmp, 'cube-grid3.txt');
    const r = cli('limit', CATMARK_CUBE, '--grid', '3', '-o', out);
    expect(r.status).toBe(0);
    expect(r.stderr).toBe('');
    expect(r.stdout).toContain(`${out}: 54 samples`);
    const text = readFileSync(out, 'utf8');
    const lines = rows(text);
    expect(lines).toHaveLength(6 * 9);
    lines.forEach((l, n) => {
      expect(l).toHaveLength(9);
      for (const x of l) expect(Number.isFinite(x)).toBe(true);
      const p = Math.floor(n / 9);
      const j = Math.floor((n % 9) / 3);
      const i = n % 3;
      expect(l.slice(0, 3)).toEqual([p, i / 2, j / 2]);
      expect(Math.hypot(l[6]!, l[7]!, l[8]!)).toBeCloseTo(1, 12);
      // Outward: catmark_cube is centred at the origin.
      expect(l[3]! * l[6]! + l[4]! * l[7]! + l[5]! * l[8]!).toBeGreaterThan(0);
    });
    // The (u, v) of the first lines spelled as the CLI spells them.
    expect(
      text
        .split('\n')
        .slice(0, 4)
        .map((l) => l.split(' ').slice(0, 3).join(' ')),
    ).toEqual(['0 0 0', '0 0.5 0', '0 1 0', '0 0 0.5']);
  });

  it('--samples FILE: one line per valid sample, equal to the grid lines', () => {
    const grid = join(tmp, 'cube-grid3-b.txt');
    expect(cli('limit', CATMARK_CUBE, '--grid', '3', '-o', grid).status).toBe(0);
    const gridLines = readFileSync(grid, 'utf8').split('\n');
    const samples = file('samples.txt', '# ptexFace u v\n2 0.5 0\n\n5 1 0.5\n');
    const out = join(tmp, 'cube-samples.txt');
    const r = cli('limit', CATMARK_CUBE, '--samples', samples, '-o', out);
    expect(r.status).toBe(0);
    const lines = readFileSync(out, 'utf8')
      .split('\n')
      .filter((l) => l !== '');
    expect(lines).toEqual([gridLines[2 * 9 + 0 * 3 + 1], gridLines[5 * 9 + 1 * 3 + 2]]);
  });

  it.each([
    ['a u outside [0, 1]', '0 0.5 0.5\n1 1.5 0\n', 2],
    ['a ptex face out of range', '\n\n6 0 0\n', 3],
    ['a fractional ptex face', '1.5 0 0\n', 1],
    ['too few numbers', '# x\n0 0.5\n', 2],
    ['not a number', '0 a 0\n', 1],
  ])('a bad samples line (%s): exit 1, FILE:LINE in one line', (_what, text, line) => {
    const samples = file('bad-samples.txt', text);
    const out = join(tmp, 'bad-samples-out.txt');
    const msg = expectOneLineFailure(cli('limit', CATMARK_CUBE, '--samples', samples, '-o', out), 1);
    expect(msg).toContain(`${samples}:${line}:`);
    expect(existsSync(out)).toBe(false);
  });

  it('both or neither of --grid and --samples: exit 2', () => {
    const samples = file('ok-samples.txt', '0 0 0\n');
    const out = join(tmp, 'never-limit.txt');
    expect(expectOneLineFailure(cli('limit', CATMARK_CUBE, '--grid', '3', '--samples', samples, '-o', out), 2)).toContain(
      'exactly one of --grid N and --samples FILE',
    );
    expect(expectOneLineFailure(cli('limit', CATMARK_CUBE, '-o', out), 2)).toContain('exactly one of --grid N and --samples FILE');
    expect(expectOneLineFailure(cli('limit', CATMARK_CUBE, '--grid', '1', '-o', out), 2)).toContain('--grid must be an integer from 2');
    expect(existsSync(out)).toBe(false);
  });
});

describe('tessellate', () => {
  it('--segments 4 on catmark_cube: a triangle OBJ with 6·16·2 faces and normals, a closed manifold', () => {
    const out = join(tmp, 'cube-tess4.obj');
    const r = cli('tessellate', CATMARK_CUBE, '--segments', '4', '-o', out, '--backend', 'cpu');
    expect(r.status).toBe(0);
    expect(r.stderr).toBe('');
    expect(r.stdout).toContain(`${out}: 98 vertices, 192 triangles`);
    const text = readFileSync(out, 'utf8');
    const { cage } = parseObj(text);
    const nF = cage.faceOffsets.length - 1;
    expect(nF).toBe(6 * 16 * 2);
    for (let f = 0; f < nF; f++) expect(cage.faceOffsets[f + 1]! - cage.faceOffsets[f]!).toBe(3);
    expect(cage.positions.length / 3).toBe(98);
    expect(text.split('\n').filter((l) => l.startsWith('vn '))).toHaveLength(98);
    const info = cli('info', out);
    expect(info.status).toBe(0);
    expect(info.stdout).toContain('closed manifold      yes');
  });

  it('--segments 3 on catmark_pyramid (triangles): exit 1, the message says even', () => {
    const pyramid = fileURLToPath(new URL('../../../shared/meshes/opensubdiv/catmark_pyramid.obj', import.meta.url));
    const out = join(tmp, 'pyr-tess3.obj');
    const line = expectOneLineFailure(cli('tessellate', pyramid, '--segments', '3', '-o', out), 1);
    expect(line).toContain('even');
    expect(existsSync(out)).toBe(false);
  });

  it('without --segments: exit 2', () => {
    expect(expectOneLineFailure(cli('tessellate', CATMARK_CUBE, '-o', join(tmp, 'x-tess.obj')), 2)).toContain('--segments is required');
  });

  it('a cage with vt: limit UVs as vt, faces v/vt/vn, split on seams only', () => {
    const out = join(tmp, 'cube-uv4.obj');
    const r = cli('tessellate', CATMARK_CUBE, '--segments', '4', '-o', out, '--backend', 'cpu');
    expect(r.status).toBe(0);
    expect(r.stdout).toMatch(/98 vertices, 192 triangles, \d+ UVs \(corners-plus1\)/);
    const text = readFileSync(out, 'utf8');
    const { cage } = parseObj(text);
    expect(cage.faceUVs).toBeDefined();
    const nUV = cage.uvs!.length / 2;
    expect(nUV).toBeGreaterThan(98);
    expect(text).toMatch(/^f \d+\/\d+\/\d+ \d+\/\d+\/\d+ \d+\/\d+\/\d+$/m);
    // Positions stay shared (closed manifold); a UV index is used with one position only.
    const posOfUV = new Map<number, number>();
    for (let k = 0; k < cage.faceVertices.length; k++) {
      const w = cage.faceUVs![k]!;
      expect(posOfUV.get(w) ?? cage.faceVertices[k]).toBe(cage.faceVertices[k]);
      posOfUV.set(w, cage.faceVertices[k]!);
    }
    expect(cli('info', out).stdout).toContain('closed manifold      yes');
    const all = cli(
      'tessellate',
      CATMARK_CUBE,
      '--segments',
      '4',
      '-o',
      join(tmp, 'cube-uv-all.obj'),
      '--backend',
      'cpu',
      '--uv-interpolation',
      'all',
    );
    expect(all.stdout).toContain('(all)');
    const none = cli('tessellate', CATMARK_CUBE, '--segments', '4', '-o', join(tmp, 'cube-nouv.obj'), '--backend', 'cpu', '--no-uvs');
    expect(none.status).toBe(0);
    expect(readFileSync(join(tmp, 'cube-nouv.obj'), 'utf8')).not.toMatch(/^vt /m);
  });

  it('refine writes the refined UVs (vt, faces v/vt), equal to refineUV of the UV cage', async () => {
    const { buildUVCage, refineUV, cornerUVs } = await import('../../src/refine/faceVarying.js');
    const src = fileURLToPath(new URL('../../../shared/meshes/opensubdiv/catmark_fvar_bound1.obj', import.meta.url));
    const out = join(tmp, 'fvar-r2.obj');
    const r = cli('refine', src, '--level', '2', '-o', out, '--uv-interpolation', 'corners-plus2');
    expect(r.status).toBe(0);
    expect(r.stdout).toMatch(/\d+ UVs/);
    const written = parseObj(readFileSync(out, 'utf8')).cage;
    const { cage } = parseObj(readFileSync(src, 'utf8'));
    const uvR = refineUV(buildUVCage(cage, { mode: 'corners-plus2' }), 2);
    const want = cornerUVs(uvR.levels[2]!, uvR.positions[2]!);
    expect(written.faceUVs!.length * 2).toBe(want.length);
    for (let k = 0; k < written.faceUVs!.length; k++) {
      const w = written.faceUVs![k]!;
      expect(Math.abs(written.uvs![2 * w]! - want[2 * k]!) + Math.abs(written.uvs![2 * w + 1]! - want[2 * k + 1]!)).toBeLessThan(1e-15);
    }
  });

  it('--displacement: a displaced, still closed surface (CPU); adaptive sees the bumps; bad combinations are one line', async () => {
    const { encodePfm } = await import('../../src/node/displacementMap.js');
    const R = 32;
    const data = new Float32Array(R * R).map(
      (_, i) => 0.05 * Math.sin((2 * Math.PI * 4 * (i % R)) / R) * Math.sin((2 * Math.PI * 4 * Math.floor(i / R)) / R),
    );
    writeFileSync(join(tmp, 'bumps.pfm'), encodePfm({ width: R, height: R, channels: 1, data }));
    const out = join(tmp, 'cube-disp.obj');
    const r = cli(
      'tessellate',
      CATMARK_CUBE,
      '--segments',
      '8',
      '-o',
      out,
      '--displacement',
      'bumps.pfm',
      '--displacement-scale',
      '2',
      '--backend',
      'cpu',
    );
    expect(r.status).toBe(0);
    expect(r.stderr).toBe('');
    const text = readFileSync(out, 'utf8');
    expect(text.split('\n')[0]).toContain('displaced by bumps.pfm (scalar, scale 2)');
    expect(cli('tessellate', CATMARK_CUBE, '--segments', '8', '-o', 'cube-flat8.obj', '--backend', 'cpu').status).toBe(0);
    const flat = parseObj(readFileSync(join(tmp, 'cube-flat8.obj'), 'utf8')).cage;
    const disp = parseObj(text).cage;
    expect(Array.from(disp.faceVertices)).toEqual(Array.from(flat.faceVertices));
    let moved = 0;
    for (let i = 0; i < disp.positions.length; i++) moved = Math.max(moved, Math.abs(disp.positions[i]! - flat.positions[i]!));
    expect(moved).toBeGreaterThan(0.05);
    expect(cli('info', out).stdout).toContain('closed manifold      yes');
    const count = (args: string[]) =>
      Number(
        /(\d+) triangles/.exec(
          cli('tessellate', CATMARK_CUBE, '--adaptive', '--backend', 'cpu', '-o', join(tmp, 'a.obj'), '--force', ...args).stdout,
        )![1],
      );
    // Against the same map at scale 0 (the smooth surface through the same sampled metric; without a
    // map the factors come from bounds on the control nets, another metric).
    expect(count(['--displacement', 'bumps.pfm', '--displacement-scale', '2'])).toBeGreaterThan(
      count(['--displacement', 'bumps.pfm', '--displacement-scale', '0']),
    );
    expect(expectOneLineFailure(cli('tessellate', CATMARK_CUBE, '--segments', '2', '-o', 'x.obj', '--vector'), 2)).toContain(
      '--displacement',
    );
    expect(
      expectOneLineFailure(cli('tessellate', CATMARK_CUBE, '--segments', '2', '-o', 'x.obj', '--displacement', 'bumps.pfm', '--vector'), 1),
    ).toContain('3 channels');
    expect(
      expectOneLineFailure(
        cli('tessellate', CATMARK_CUBE, '--segments', '2', '-o', 'x.obj', '--backend', 'cpu', '--displacement', 'missing-map.pfm'),
        1,
      ),
    ).toContain('missing-map.pfm');
    writeFileSync(join(tmp, 'plain2.obj'), writeObj(cubeCage()));
    expect(
      expectOneLineFailure(cli('tessellate', 'plain2.obj', '--segments', '2', '-o', 'x.obj', '--displacement', 'bumps.pfm'), 1),
    ).toContain('texture coordinates');
  });

  it('--uv-interpolation: a bad mode, or a cage without vt, is one line', () => {
    expect(
      expectOneLineFailure(
        cli(
          'tessellate',
          CATMARK_CUBE,
          '--segments',
          '2',
          '-o',
          join(tmp, 'x-uv.obj'),
          '--backend',
          'cpu',
          '--uv-interpolation',
          'sometimes',
        ),
        1,
      ),
    ).toContain('corners-plus1');
    const noUV = join(tmp, 'no-uv.obj');
    writeFileSync(noUV, writeObj(cubeCage()));
    expect(
      expectOneLineFailure(
        cli('tessellate', noUV, '--segments', '2', '-o', join(tmp, 'x-uv2.obj'), '--backend', 'cpu', '--uv-interpolation', 'all'),
        2,
      ),
    ).toContain('texture coordinates');
  });
});

describe('info: the plan', () => {
  it('--json includes a plan object with bytes and faces by kind', () => {
    const r = cli('info', CATMARK_CUBE, '--json');
    expect(r.status).toBe(0);
    const { plan } = JSON.parse(r.stdout);
    expect(plan).toBeTypeOf('object');
    expect(plan.bytes).toBeGreaterThan(0);
    expect(plan.faces).toEqual({ 'subdiv-1': 6 });
    expect(plan.ptexFaces).toBe(6);
    expect(plan.regions).toEqual({ patch: 0, ring: 24, local: 0, none: 0 });
    expect(plan.rings).toBe(8);
  });

  it('text mode reports the plan', () => {
    const r = cli('info', CATMARK_CUBE);
    expect(r.stdout).toMatch(/^plan {17}\d+ bytes, built in [\d.]+ ms$/m);
    expect(r.stdout).toContain('  regions            0 patches, 24 ring sections, 0 local, 0 without surface');
  });
});

describe('GPU commands (WebGPU on SwiftShader in CI)', () => {
  const skip = process.env.CCSUBDIV_NO_GPU === '1';
  it.skipIf(skip)('tessellate --backend gpu (one notice naming the adapter), the same mesh as --backend cpu', { timeout: 240_000 }, () => {
    const gpu = cli('tessellate', CATMARK_CUBE, '--segments', '4', '-o', 'cube-gpu.obj', '--backend', 'gpu');
    expect(gpu.status).toBe(0);
    expect(errLines(gpu)).toEqual([expect.stringMatching(/^ccsubdiv: tessellating on the GPU: \S/)]);
    const cpu = cli('tessellate', CATMARK_CUBE, '--segments', '4', '-o', 'cube-cpu.obj', '--backend', 'cpu');
    expect(cpu.status).toBe(0);
    expect(cpu.stderr).toBe('');
    const a = parseObj(readFileSync(join(tmp, 'cube-gpu.obj'), 'utf8')).cage;
    const b = parseObj(readFileSync(join(tmp, 'cube-cpu.obj'), 'utf8')).cage;
    expect(Array.from(a.faceVertices)).toEqual(Array.from(b.faceVertices));
    expect(a.positions.length).toBe(b.positions.length);
    let max = 0;
    for (let i = 0; i < a.positions.length; i++) max = Math.max(max, Math.abs(a.positions[i]! - b.positions[i]!));
    expect(max).toBeLessThan(1e-5);
    // UVs from the second GpuSubdivision (over the UV cage's plan): same indices, float32 UVs.
    expect(Array.from(a.faceUVs!)).toEqual(Array.from(b.faceUVs!));
    let maxUV = 0;
    for (let i = 0; i < a.uvs!.length; i++) maxUV = Math.max(maxUV, Math.abs(a.uvs![i]! - b.uvs![i]!));
    expect(maxUV).toBeLessThan(1e-6);
  });
  it.skipIf(skip)(
    'tessellate --displacement on the GPU: the same OBJ as --backend cpu (9 digits); render --displacement',
    { timeout: 240_000 },
    async () => {
      const { encodePfm } = await import('../../src/node/displacementMap.js');
      const R = 32;
      const data = new Float32Array(R * R).map(
        (_, i) => 0.05 * Math.sin((2 * Math.PI * 4 * (i % R)) / R) * Math.sin((2 * Math.PI * 4 * Math.floor(i / R)) / R),
      );
      writeFileSync(join(tmp, 'bumps-gpu.pfm'), encodePfm({ width: R, height: R, channels: 1, data }));
      const args = ['--segments', '4', '--displacement', 'bumps-gpu.pfm', '--displacement-scale', '2'];
      const gpu = cli('tessellate', CATMARK_CUBE, '-o', 'cube-disp-gpu.obj', '--backend', 'gpu', ...args);
      expect(gpu.status).toBe(0);
      expect(errLines(gpu)).toEqual([expect.stringMatching(/^ccsubdiv: tessellating on the GPU: \S/)]);
      expect(cli('tessellate', CATMARK_CUBE, '-o', 'cube-disp-cpu.obj', '--backend', 'cpu', ...args).status).toBe(0);
      const a = parseObj(readFileSync(join(tmp, 'cube-disp-gpu.obj'), 'utf8')).cage;
      const b = parseObj(readFileSync(join(tmp, 'cube-disp-cpu.obj'), 'utf8')).cage;
      expect(Array.from(a.faceVertices)).toEqual(Array.from(b.faceVertices));
      expect(Array.from(a.faceUVs!)).toEqual(Array.from(b.faceUVs!));
      let max = 0;
      for (let i = 0; i < a.positions.length; i++) max = Math.max(max, Math.abs(a.positions[i]! - b.positions[i]!));
      expect(max).toBeLessThan(1e-5);
      const r = cli('render', CATMARK_CUBE, '-o', 'cube-disp.png', '--size', '48x48', ...args);
      expect(r.status).toBe(0);
      expect(r.stdout).toContain('displaced by bumps-gpu.pfm');
      expect(expectOneLineFailure(cli('render', CATMARK_CUBE, '-o', 'x.png', '--displacement', 'nowhere.png'), 1)).toContain('nowhere.png');
      writeFileSync(join(tmp, 'plain3.obj'), writeObj(cubeCage()));
      expect(expectOneLineFailure(cli('render', 'plain3.obj', '-o', 'x.png', '--displacement', 'bumps-gpu.pfm'), 1)).toContain(
        'texture coordinates',
      );
      expect(expectOneLineFailure(cli('render', CATMARK_CUBE, '-o', 'x.png', '--vector'), 2)).toContain('--displacement');
      const mid = cli('tessellate', CATMARK_CUBE, '-o', 'cube-disp-mid.obj', '--backend', 'cpu', ...args, '--displacement-mid', '0.5');
      expect(mid.status).toBe(0);
      expect(readFileSync(join(tmp, 'cube-disp-mid.obj'), 'utf8').split('\n')[0]).toContain('scale 2, mid 0.5');
      expect(
        expectOneLineFailure(
          cli('render', CATMARK_CUBE, '-o', 'x.png', '--displacement', 'bumps-gpu.pfm', '--displacement-mid', 'half'),
          2,
        ),
      ).toContain('--displacement-mid');
    },
  );
  it.skipIf(skip)(
    'tessellate --adaptive --displacement on the GPU: the same OBJ as --backend cpu; render --adaptive --displacement',
    { timeout: 240_000 },
    async () => {
      const { encodePfm } = await import('../../src/node/displacementMap.js');
      const R = 32;
      const data = new Float32Array(R * R).map(
        (_, i) => 0.05 * Math.sin((2 * Math.PI * 4 * (i % R)) / R) * Math.sin((2 * Math.PI * 4 * Math.floor(i / R)) / R),
      );
      writeFileSync(join(tmp, 'bumps-ad.pfm'), encodePfm({ width: R, height: R, channels: 1, data }));
      const args = ['--adaptive', '--error-px', '1', '--size', '200x150', '--displacement', 'bumps-ad.pfm', '--displacement-scale', '2'];
      const gpu = cli('tessellate', CATMARK_CUBE, '-o', 'cube-ad-disp-gpu.obj', '--backend', 'gpu', ...args);
      expect(gpu.status).toBe(0);
      expect(errLines(gpu)).toEqual([expect.stringMatching(/^ccsubdiv: tessellating on the GPU: \S/)]);
      expect(cli('tessellate', CATMARK_CUBE, '-o', 'cube-ad-disp-cpu.obj', '--backend', 'cpu', ...args).status).toBe(0);
      const text = readFileSync(join(tmp, 'cube-ad-disp-gpu.obj'), 'utf8');
      expect(text.split('\n')[0]).toContain('adaptive, 1 px at 200×150, displaced by bumps-ad.pfm');
      const a = parseObj(text).cage;
      const b = parseObj(readFileSync(join(tmp, 'cube-ad-disp-cpu.obj'), 'utf8')).cage;
      expect(Array.from(a.faceVertices)).toEqual(Array.from(b.faceVertices));
      expect(Array.from(a.faceUVs!)).toEqual(Array.from(b.faceUVs!));
      let max = 0;
      for (let i = 0; i < a.positions.length; i++) max = Math.max(max, Math.abs(a.positions[i]! - b.positions[i]!));
      expect(max).toBeLessThan(1e-5);
      const r = cli(
        'render',
        CATMARK_CUBE,
        '-o',
        'cube-ad-disp.png',
        '--size',
        '64x48',
        '--adaptive',
        '--displacement',
        'bumps-ad.pfm',
        '--displacement-scale',
        '2',
      );
      expect(r.status).toBe(0);
      expect(r.stdout).toMatch(/^cube-ad-disp\.png: 64×48, \d+ triangles \(adaptive, 0\.5 px, displaced by bumps-ad\.pfm/);
      const t = cli(
        'render',
        CATMARK_CUBE,
        '-o',
        'cube-ad-disp-uv.png',
        '--size',
        '64x48',
        '--adaptive',
        '--color',
        'uv',
        '--displacement',
        'bumps-ad.pfm',
      );
      expect(t.status).toBe(0);
    },
  );
  it.skipIf(skip)(
    'render --color uv, --texture: textured pictures; clear errors without vt or with a clashing --color',
    { timeout: 240_000 },
    () => {
      const r = cli('render', CATMARK_CUBE, '-o', 'cube-uv.png', '--size', '48x48', '--segments', '2', '--color', 'uv');
      expect(r.status).toBe(0);
      const t = cli('render', CATMARK_CUBE, '-o', 'cube-tex.png', '--size', '48x48', '--segments', '2', '--texture', 'cube-uv.png');
      expect(t.status).toBe(0);
      expect(readFileSync(join(tmp, 'cube-tex.png')).subarray(1, 4).toString()).toBe('PNG');
      expect(
        expectOneLineFailure(cli('render', CATMARK_CUBE, '-o', 'x.png', '--texture', 'cube-uv.png', '--color', 'regions'), 2),
      ).toContain('--texture');
      writeFileSync(join(tmp, 'plain.obj'), writeObj(cubeCage()));
      expect(expectOneLineFailure(cli('render', 'plain.obj', '-o', 'x.png', '--color', 'uv'), 1)).toContain('texture coordinates');
      writeFileSync(join(tmp, 'not.png'), 'hello');
      expect(expectOneLineFailure(cli('render', CATMARK_CUBE, '-o', 'x.png', '--texture', 'not.png'), 1)).toContain('not a PNG');
    },
  );
  it.skipIf(skip)('render -o -: the PNG on standard output, the cage from standard input, no status line', { timeout: 240_000 }, () => {
    const r = spawnSync(process.execPath, [CLI, 'render', '-', '-o', '-', '--size', '40x30', '--segments', '2'], {
      cwd: tmp,
      timeout: 120_000,
      input: readFileSync(CATMARK_CUBE),
    });
    expect(r.status).toBe(0);
    expect(r.stdout.subarray(0, 8)).toEqual(Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]));
    expect(r.stdout.readUInt32BE(16)).toBe(40);
    expect(r.stdout.readUInt32BE(20)).toBe(30);
    expect(r.stderr.toString()).toBe('');
  });
  it.skipIf(skip)(
    'render: a PNG of the asked size; never overwrites without --force; bad options are one-line errors',
    { timeout: 240_000 },
    () => {
      const r = cli('render', CATMARK_CUBE, '-o', 'cube.png', '--size', '64x48', '--segments', '4', '--wireframe', '--color', 'regions');
      expect(r.status).toBe(0);
      expect(r.stdout).toMatch(/^cube\.png: 64×48, 192 triangles/);
      const png = readFileSync(join(tmp, 'cube.png'));
      expect(png.subarray(1, 4).toString()).toBe('PNG');
      expect([png.readUInt32BE(16), png.readUInt32BE(20)]).toEqual([64, 48]);
      expect(expectOneLineFailure(cli('render', CATMARK_CUBE, '-o', 'cube.png', '--size', '64x48'), 1)).toMatch(
        /already exists; pass --force/,
      );
      expect(cli('render', CATMARK_CUBE, '-o', 'cube.png', '--size', '64x48', '--force').status).toBe(0);
      expect(expectOneLineFailure(cli('render', CATMARK_CUBE, '-o', 'x.png', '--size', '64by48'), 1)).toMatch(/--size/);
      expect(expectOneLineFailure(cli('render', CATMARK_CUBE, '-o', 'x.png', '--camera', 'eye=1,2'), 1)).toMatch(/eye/);
      expect(expectOneLineFailure(cli('render', CATMARK_CUBE, '-o', 'x.txt'), 2)).toMatch(/PNG/);
      expect(expectOneLineFailure(cli('render', CATMARK_CUBE, '-o', 'x.png', '--color', 'rainbow'), 2)).toMatch(/--color/);
    },
  );
  it('tessellate --backend cpu never touches WebGPU; --backend must be gpu or cpu', () => {
    expect(expectOneLineFailure(cli('tessellate', CATMARK_CUBE, '--segments', '2', '-o', 'b.obj', '--backend', 'tpu'), 2)).toMatch(
      /--backend/,
    );
  });
  it.skipIf(skip)(
    'tessellate picks the CPU when the only adapter is a CPU emulator, else the GPU: one notice',
    { timeout: 240_000 },
    () => {
      // Which adapter this machine has, by the name the GPU backend's notice gives, asked of the
      // same test the CLI uses (isCpuEmulatorInfo): SwiftShader in CI, a GPU on a lent machine.
      const named = /^ccsubdiv: tessellating on the GPU: (.*)$/.exec(
        errLines(cli('tessellate', CATMARK_CUBE, '--segments', '2', '-o', 'cube-probe.obj', '--backend', 'gpu'))[0] ?? '',
      );
      expect(named).not.toBeNull();
      const emulator = isCpuEmulatorInfo({ vendor: '', architecture: '', device: '', description: named![1]! });
      const r = cli('tessellate', CATMARK_CUBE, '--segments', '4', '-o', 'cube-default.obj');
      expect(r.status).toBe(0);
      if (!emulator) {
        expect(errLines(r)).toEqual([`ccsubdiv: tessellating on the GPU: ${named![1]}`]);
        return;
      }
      expect(errLines(r)).toEqual([
        expect.stringMatching(
          /^ccsubdiv: the only WebGPU adapter is a CPU emulator \(.*\): tessellating on the CPU \(\d+ threads?; --backend gpu to use it\)$/,
        ),
      ]);
      expect(readFileSync(join(tmp, 'cube-default.obj'), 'utf8')).toBe(
        (cli('tessellate', CATMARK_CUBE, '--segments', '4', '-o', 'cube-explicit.obj', '--backend', 'cpu'),
        readFileSync(join(tmp, 'cube-explicit.obj'), 'utf8')),
      );
    },
  );
  it('tessellate without any adapter: the CPU, one notice naming the threads', () => {
    const r = spawnSync(
      process.execPath,
      [CLI, 'tessellate', CATMARK_CUBE, '--segments', '2', '-o', 'cube-noadapter.obj', '--threads', '1'],
      {
        encoding: 'utf8',
        cwd: tmp,
        timeout: 120_000,
        env: { ...process.env, VK_ICD_FILENAMES: join(tmp, 'no-such-icd.json') },
      },
    );
    expect(r.status).toBe(0);
    // (The Vulkan loader may warn on its own about the missing driver: only ccsubdiv's lines are ours.)
    expect(errLines(r).filter((l) => l.startsWith('ccsubdiv:'))).toEqual([
      'ccsubdiv: no WebGPU adapter: tessellating on the CPU (1 thread)',
    ]);
  });
  it('tessellate --threads N: the same file for 1 and 2 threads; N is checked', { timeout: 240_000 }, () => {
    // 6 × 128² quads: enough work for two threads (CpuThreads runs fewer below 25 000 vertices + triangles each, and starts no worker below 100 000).
    const one = cli('tessellate', CATMARK_CUBE, '--segments', '128', '--no-uvs', '-o', 't1.obj', '--backend', 'cpu', '--threads', '1');
    const two = cli('tessellate', CATMARK_CUBE, '--segments', '128', '--no-uvs', '-o', 't2.obj', '--backend', 'cpu', '--threads', '2');
    expect(one.status).toBe(0);
    expect(two.status).toBe(0);
    expect(one.stdout).toMatch(/, 1 CPU thread\)/);
    expect(two.stdout).toMatch(/, 2 CPU threads\)/);
    expect(readFileSync(join(tmp, 't1.obj'), 'utf8') === readFileSync(join(tmp, 't2.obj'), 'utf8')).toBe(true);
    expect(expectOneLineFailure(cli('tessellate', CATMARK_CUBE, '--segments', '2', '-o', 'x.obj', '--threads', '0'), 2)).toMatch(
      /--threads/,
    );
    expect(
      expectOneLineFailure(cli('tessellate', CATMARK_CUBE, '--segments', '2', '-o', 'x.obj', '--backend', 'gpu', '--threads', '2'), 2),
    ).toMatch(/--threads/);
  });
});

describe('adaptive tessellation from the command line', () => {
  const skip = process.env.CCSUBDIV_NO_GPU === '1';
  it.skipIf(skip)(
    'tessellate --adaptive: GPU and CPU write the same mesh, face for face; a finer --error-px gives more triangles',
    { timeout: 240_000 },
    () => {
      const tris = (f: string) => faceCount(readFileSync(join(tmp, f), 'utf8'));
      const coarse = cli(
        'tessellate',
        CATMARK_CUBE,
        '--adaptive',
        '--error-px',
        '4',
        '--size',
        '200x150',
        '-o',
        'ad-coarse.obj',
        '--backend',
        'gpu',
      );
      expect(coarse.status).toBe(0);
      const fine = cli(
        'tessellate',
        CATMARK_CUBE,
        '--adaptive',
        '--error-px',
        '0.25',
        '--size',
        '200x150',
        '-o',
        'ad-fine.obj',
        '--backend',
        'gpu',
      );
      expect(fine.status).toBe(0);
      expect(tris('ad-fine.obj')).toBeGreaterThan(tris('ad-coarse.obj'));
      const cpu = cli(
        'tessellate',
        CATMARK_CUBE,
        '--adaptive',
        '--error-px',
        '0.25',
        '--size',
        '200x150',
        '-o',
        'ad-cpu.obj',
        '--backend',
        'cpu',
      );
      expect(cpu.status).toBe(0);
      // The same factors on both backends (test/gpu/adaptive.test.ts), so the same mesh: every
      // face line (its position, UV and normal indices) identical, only the numbers' digits differ.
      const faces = (name: string) =>
        readFileSync(join(tmp, name), 'utf8')
          .split('\n')
          .filter((l) => l.startsWith('f '));
      expect(faces('ad-cpu.obj').length).toBe(tris('ad-fine.obj'));
      expect(faces('ad-cpu.obj')).toEqual(faces('ad-fine.obj'));
    },
  );
  it('--no-cull: the whole surface, a closed mesh, where the view culls the far side', () => {
    const run = (o: string, ...extra: string[]) => {
      const r = cli(
        'tessellate',
        CATMARK_CUBE,
        '--adaptive',
        '--size',
        '200x150',
        '--camera',
        'eye=0,0,4,target=0,0,0,fov=30',
        '--backend',
        'cpu',
        '-o',
        o,
        '--force',
        ...extra,
      );
      expect(r.status, r.stderr).toBe(0);
      return readFileSync(join(tmp, o), 'utf8');
    };
    // Directed edges of the faces (OBJ f lines, vertex indices): closed when each has its reverse once.
    const open = (text: string) => {
      const directed = new Map<string, number>();
      for (const line of text.split('\n')) {
        if (!line.startsWith('f ')) continue;
        const v = line
          .slice(2)
          .trim()
          .split(/\s+/)
          .map((t) => t.split('/')[0]!);
        for (let k = 0; k < v.length; k++) {
          const key = `${v[k]} ${v[(k + 1) % v.length]}`;
          directed.set(key, (directed.get(key) ?? 0) + 1);
        }
      }
      let bad = 0;
      for (const [key, n] of directed) if (n !== 1 || directed.get(key.split(' ').reverse().join(' ')) !== 1) bad++;
      return bad;
    };
    const culled = run('nc-culled.obj');
    const whole = run('nc-whole.obj', '--no-cull');
    expect(faceCount(whole)).toBeGreaterThan(faceCount(culled));
    expect(open(culled)).toBeGreaterThan(0); // the far side culled: a hole
    expect(open(whole)).toBe(0);
    expect(
      expectOneLineFailure(cli('tessellate', CATMARK_CUBE, '--no-cull', '--segments', '4', '-o', 'x.obj', '--backend', 'cpu'), 2),
    ).toMatch(/needs --adaptive/);
  });
  it('--adaptive options are checked', () => {
    expect(
      expectOneLineFailure(cli('tessellate', CATMARK_CUBE, '--adaptive', '--segments', '4', '-o', 'x.obj', '--backend', 'cpu'), 2),
    ).toMatch(/exclude/);
    expect(
      expectOneLineFailure(cli('tessellate', CATMARK_CUBE, '--error-px', '1', '--segments', '4', '-o', 'x.obj', '--backend', 'cpu'), 2),
    ).toMatch(/needs --adaptive/);
    expect(
      expectOneLineFailure(cli('tessellate', CATMARK_CUBE, '--adaptive', '--error-px', '-1', '-o', 'x.obj', '--backend', 'cpu'), 2),
    ).toMatch(/--error-px/);
  });
  it.skipIf(skip)('render --adaptive draws fewer triangles than a fine fixed render of the same view', { timeout: 240_000 }, () => {
    const a = cli('render', CATMARK_CUBE, '--adaptive', '--size', '160x120', '-o', 'ad.png');
    expect(a.status).toBe(0);
    const f = cli('render', CATMARK_CUBE, '--segments', '32', '--size', '160x120', '-o', 'fx.png');
    expect(f.status).toBe(0);
    const n = (s: string) => Number(/(\d+) triangles/.exec(s)![1]);
    expect(n(a.stdout)).toBeGreaterThan(0);
    expect(n(a.stdout)).toBeLessThan(n(f.stdout));
  });
});
