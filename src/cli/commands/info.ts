import { performance } from 'node:perf_hooks';
import { buildPlan, planStats } from '../../plan/plan.js';
import { buildTopology } from '../../topology/build.js';
import { topologyStats } from '../../topology/stats.js';
import { type Command, SUBDIVISION_HELP, SUBDIVISION_OPTIONS, oneInput, overrides, parseArgs } from '../args.js';
import { loadCage, printWarnings } from '../io.js';

export const info: Command = {
  name: 'info',
  synopsis: `  info IN.obj [--json]                 what the cage is made of (and its patch plan)`,
  help: `options:
  IN.obj                  the cage (- reads standard input)
  --json                  one JSON object instead of the table
${SUBDIVISION_HELP}`,
  run(argv) {
    const args = parseArgs(argv, SUBDIVISION_OPTIONS, ['json']);
    const input = oneInput(args, 'info');
    const { cage, warnings, name, parts, stage } = loadCage(input, args);
    const options = { ...cage.options, ...overrides(args) };
    // The topology on its own (its stats and warnings), then the plan (timed alone).
    const topo = buildTopology({ ...cage, options }, { file: name });
    const s = topologyStats(topo.level, cage);
    const t0 = performance.now();
    const plan = planStats(buildPlan(cage, { ...options, file: name }));
    const planMs = performance.now() - t0;
    const topoWarnings = topo.warnings;
    const allWarnings = [...warnings.map((w) => `${name}:${w.line}: ${w.message}`), ...topoWarnings.map((w) => `${name}: ${w}`)];
    if (args.options.has('json')) {
      console.log(
        JSON.stringify({
          file: name,
          options,
          ...s,
          plan: { ...plan, buildMs: planMs },
          ...(stage ? { stage, meshes: parts } : {}),
          warnings: allWarnings,
        }),
      );
      return;
    }
    const hist = (h: Record<string, number>) =>
      Object.keys(h).length
        ? Object.entries(h)
            .sort((a, b) => +a[0] - +b[0])
            .map(([k, v]) => `${k}:${v}`)
            .join(' ')
        : 'none';
    const lines = [
      `file                 ${name}`,
      `vertices             ${s.vertices}${s.unusedVertices ? ` (${s.unusedVertices} unused)` : ''}`,
      `faces                ${s.faces} (by size ${hist(s.facesBySize)})`,
      `edges                ${s.edges}`,
      `boundary edges       ${s.boundaryEdges} in ${s.boundaryLoops} loop${s.boundaryLoops === 1 ? '' : 's'}`,
      `extraordinary verts  ${s.extraordinaryVertices} (by valence ${hist(s.extraordinaryByValence)})`,
      `max valence          ${s.maxValence}`,
      `creases              ${s.semiSharpEdges} semisharp, ${s.infinitelySharpCreaseEdges} infinitely sharp edges`,
      `corners              ${s.corners}`,
      `holes                ${s.holes}`,
      `non-manifold         ${s.nonManifoldEdges} edges, ${s.nonManifoldVertices} vertices (handled as OpenSubdiv does: made sharp)`,
      `components           ${s.components}`,
      `closed manifold      ${s.closedManifold ? 'yes' : 'no'}`,
      `options              boundary ${options.boundary}, creasing ${options.creasing}, triangles ${options.triangles}`,
      `plan                 ${plan.bytes} bytes, built in ${planMs.toFixed(1)} ms`,
      `  faces              ${hist(plan.faces)}`,
      `  ptex faces         ${plan.ptexFaces}`,
      `  regions            ${plan.regions.patch} patches, ${plan.regions.ring} ring sections, ${plan.regions.local} local, ${plan.regions.none} without surface`,
      `  rings              ${plan.rings} irregular rings, ${plan.localMeshes} local meshes`,
      `  points             ${plan.points} (${plan.stencilEntries} stencil entries)`,
    ];
    if (stage)
      lines.splice(
        1,
        0,
        `meshes               ${parts.map((p) => `${p.path} (${p.numVertices} vertices, ${p.numFaces} faces)`).join(', ')}`,
      );
    console.log(lines.join('\n'));
    printWarnings([...warnings, ...topoWarnings.map((message) => ({ message }))], name);
  },
};
