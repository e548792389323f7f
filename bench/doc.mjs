// Rewrites one "## Title" section of a Markdown file in place (creating the file or the
// section when missing), so several bench scripts can each own their part of
// docs/benchmarks.md without touching the others'.
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';

export function replaceSection(path, title, body) {
  const heading = `## ${title}`;
  let text = existsSync(path)
    ? readFileSync(path, 'utf8')
    : '# Benchmarks\n\nTables written by the scripts in `bench/` (`make bench`). Timings are medians measured in one run on the machine named in each section; ratios compare numbers from the same run only.\n';
  const start = text.indexOf(`\n${heading}\n`);
  const section = `\n${heading}\n\n${body.trim()}\n`;
  if (start < 0) {
    text = text.replace(/\n*$/, '\n') + section;
  } else {
    const next = text.indexOf('\n## ', start + heading.length + 1);
    text = text.slice(0, start) + section + (next < 0 ? '' : text.slice(next));
  }
  writeFileSync(path, text);
}

/** Median of a list of numbers. */
export function median(xs) {
  const s = [...xs].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
}

/** The short commit hash of the checkout at `root`, or 'unknown'. */
export function commitOf(root) {
  try {
    return execFileSync('git', ['rev-parse', '--short', 'HEAD'], { cwd: root, encoding: 'utf8' }).trim();
  } catch {
    return 'unknown';
  }
}
