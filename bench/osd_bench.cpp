// OpenSubdiv peers of `ccsubdiv bench` (src/node/bench.ts), on the CPU, at our output size.
// Built by bench/build-osd.sh into build/osd_bench (g++ -O2 -std=c++17 ... -losdCPU -pthread).
//
//   osd_bench uniform  TOPO --faces F  [--reps N]
//     Far uniform refinement to the first level with at least F faces (our output triangles / 2):
//     refineMs = TopologyRefinerFactory::Create + RefineUniform (once per topology),
//     interpolateMs = PrimvarRefiner::Interpolate of the positions through every level (per frame),
//     single thread (Far has no threaded refinement). Prints {level, faces, vertices, refineMs, interpolateMs}.
//
//   osd_bench evaluate TOPO --points P [--reps N] [--threads T] [--isolation L]
//     Limit evaluation of P points, as many as our output vertices: setup (setupMs, once) =
//     RefineAdaptive(L, default 6) + PatchTableFactory (Gregory-basis end caps, float) +
//     StencilTableFactory (refined vertices as stencils of the cage, factorized) with the local
//     point stencils appended + PatchMap; per frame: stencilMs = StencilTable::UpdateValues of all
//     refined and local points from the cage (split over the threads), evaluateMs = for each
//     point PatchMap::FindPatch + PatchTable::EvaluateBasis + position, du, dv, normal written as
//     6 floats (the 24 bytes of our output vertex), over T threads (default: all cores). Points:
//     ptex faces in Far::PtexIndices order, a g×g grid on each (g = ceil(sqrt(P / ptex faces))),
//     the first P of them. Prints {points, threads, isolation, setupMs, stencilMs, evaluateMs}.
//
// TOPO is the plain text src/node/bench.ts writes (osdTopologyText): "V F", V lines "x y z",
// F lines "n v0 … v(n−1)", then "C" and C lines "a b sharpness" (edge creases), "K" and K lines
// "v sharpness" (corners), "H" and one line of H hole faces (when H > 0), and one line
// "boundary creasing triangles" (ccsubdiv's option names). Times are medians of N runs (default 5).
#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTable.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/ptexIndices.h>
#include <opensubdiv/far/stencilTable.h>
#include <opensubdiv/far/stencilTableFactory.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

using namespace OpenSubdiv;
using Clock = std::chrono::steady_clock;

namespace {

[[noreturn]] void fail(const std::string& m) {
    std::fprintf(stderr, "osd_bench: %s\n", m.c_str());
    std::exit(1);
}

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Topo {
    std::vector<float> positions;
    std::vector<int> sizes, indices, creasePairs, cornerVerts, holes;
    std::vector<float> creaseWeights, cornerWeights;
    Sdc::Options sdc;
};

Topo readTopo(const std::string& path) {
    std::ifstream in(path);
    if (!in) fail(path + ": cannot open");
    Topo t;
    int nv = 0, nf = 0;
    in >> nv >> nf;
    t.positions.resize(3 * static_cast<size_t>(nv));
    for (auto& x : t.positions) in >> x;
    t.sizes.resize(nf);
    for (int f = 0; f < nf; ++f) {
        in >> t.sizes[f];
        for (int k = 0; k < t.sizes[f]; ++k) {
            int v;
            in >> v;
            t.indices.push_back(v);
        }
    }
    int nc = 0;
    in >> nc;
    for (int i = 0; i < nc; ++i) {
        int a, b;
        float s;
        in >> a >> b >> s;
        t.creasePairs.push_back(a);
        t.creasePairs.push_back(b);
        t.creaseWeights.push_back(s);
    }
    int nk = 0;
    in >> nk;
    for (int i = 0; i < nk; ++i) {
        int v;
        float s;
        in >> v >> s;
        t.cornerVerts.push_back(v);
        t.cornerWeights.push_back(s);
    }
    int nh = 0;
    in >> nh;
    t.holes.resize(nh);
    for (auto& h : t.holes) in >> h;
    std::string boundary, creasing, triangles;
    in >> boundary >> creasing >> triangles;
    if (!in) fail(path + ": truncated topology");
    t.sdc.SetVtxBoundaryInterpolation(boundary == "none" ? Sdc::Options::VTX_BOUNDARY_NONE
                                      : boundary == "edge-and-corner" ? Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER
                                                                      : Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
    t.sdc.SetCreasingMethod(creasing == "chaikin" ? Sdc::Options::CREASE_CHAIKIN : Sdc::Options::CREASE_UNIFORM);
    t.sdc.SetTriangleSubdivision(triangles == "smooth" ? Sdc::Options::TRI_SUB_SMOOTH : Sdc::Options::TRI_SUB_CATMARK);
    return t;
}

Far::TopologyRefiner* createRefiner(const Topo& t) {
    Far::TopologyDescriptor d;
    d.numVertices = static_cast<int>(t.positions.size() / 3);
    d.numFaces = static_cast<int>(t.sizes.size());
    d.numVertsPerFace = t.sizes.data();
    d.vertIndicesPerFace = t.indices.data();
    d.numCreases = static_cast<int>(t.creaseWeights.size());
    d.creaseVertexIndexPairs = t.creasePairs.data();
    d.creaseWeights = t.creaseWeights.data();
    d.numCorners = static_cast<int>(t.cornerWeights.size());
    d.cornerVertexIndices = t.cornerVerts.data();
    d.cornerWeights = t.cornerWeights.data();
    d.numHoles = static_cast<int>(t.holes.size());
    d.holeIndices = t.holes.data();
    using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
    Far::TopologyRefiner* r = Factory::Create(d, Factory::Options(Sdc::SCHEME_CATMARK, t.sdc));
    if (!r) fail("TopologyRefinerFactory::Create failed");
    return r;
}

struct P3 {
    float p[3];
    void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0; }
    void AddWithWeight(const P3& s, float w) {
        p[0] += w * s.p[0];
        p[1] += w * s.p[1];
        p[2] += w * s.p[2];
    }
};

int uniform(const Topo& t, long targetFaces, int reps) {
    // The level: faces grow 4× per level after the first (n-gons become n quads at level 1).
    std::unique_ptr<Far::TopologyRefiner> probe(createRefiner(t));
    long faces1 = 0;
    for (int f = 0; f < probe->GetLevel(0).GetNumFaces(); ++f) faces1 += probe->GetLevel(0).GetFaceVertices(f).size() == 4 ? 4 : probe->GetLevel(0).GetFaceVertices(f).size();
    int level = 1;
    long faces = faces1;
    while (faces < targetFaces && level < 10) {
        faces *= 4;
        ++level;
    }
    std::vector<double> refineMs, interpMs;
    int outFaces = 0, outVerts = 0;
    for (int r = 0; r < reps + 1; ++r) {
        Clock::time_point t0 = Clock::now();
        std::unique_ptr<Far::TopologyRefiner> refiner(createRefiner(t));
        Far::TopologyRefiner::UniformOptions uo(level);
        uo.fullTopologyInLastLevel = false;
        refiner->RefineUniform(uo);
        const double rm = msSince(t0);
        std::vector<P3> verts(refiner->GetNumVerticesTotal());
        for (size_t i = 0; i < t.positions.size() / 3; ++i)
            for (int k = 0; k < 3; ++k) verts[i].p[k] = t.positions[3 * i + k];
        t0 = Clock::now();
        Far::PrimvarRefiner primvar(*refiner);
        P3* src = verts.data();
        for (int l = 1; l <= level; ++l) {
            P3* dst = src + refiner->GetLevel(l - 1).GetNumVertices();
            primvar.Interpolate(l, src, dst);
            src = dst;
        }
        const double im = msSince(t0);
        if (r > 0) {  // the first run is a warm-up
            refineMs.push_back(rm);
            interpMs.push_back(im);
        }
        outFaces = refiner->GetLevel(level).GetNumFaces();
        outVerts = refiner->GetLevel(level).GetNumVertices();
    }
    std::printf("{\"level\":%d,\"faces\":%d,\"vertices\":%d,\"refineMs\":%.4f,\"interpolateMs\":%.4f}\n", level, outFaces, outVerts,
                median(refineMs), median(interpMs));
    return 0;
}

int evaluate(const Topo& t, long numPoints, int reps, int threads, int isolation) {
    Clock::time_point t0 = Clock::now();
    std::unique_ptr<Far::TopologyRefiner> refiner(createRefiner(t));
    typedef Far::PatchTableFactory::Options PO;
    PO po(static_cast<unsigned int>(isolation));
    po.SetEndCapType(PO::ENDCAP_GREGORY_BASIS);
    po.useInfSharpPatch = true;
    refiner->RefineAdaptive(po.GetRefineAdaptiveOptions());
    std::unique_ptr<const Far::PatchTable> table(Far::PatchTableFactory::Create(*refiner, po));
    if (!table) fail("PatchTableFactory::Create failed");
    Far::StencilTableFactory::Options so;
    so.generateOffsets = true;
    so.generateIntermediateLevels = true;
    so.factorizeIntermediateLevels = true;
    std::unique_ptr<const Far::StencilTable> base(Far::StencilTableFactory::Create(*refiner, so));
    const Far::StencilTable* withLocal = table->GetLocalPointStencilTable()
                                             ? Far::StencilTableFactory::AppendLocalPointStencilTable(*refiner, base.get(), table->GetLocalPointStencilTable())
                                             : nullptr;
    std::unique_ptr<const Far::StencilTable> all(withLocal ? withLocal : nullptr);
    const Far::StencilTable* stencils = all ? all.get() : base.get();
    Far::PtexIndices ptex(*refiner);
    Far::PatchMap patchMap(*table);
    const double setupMs = msSince(t0);

    const int nCage = refiner->GetLevel(0).GetNumVertices();
    const int nStencils = stencils->GetNumStencils();
    // Buffer: cage, then every stencil's point (refined vertices after level 0, then local points).
    std::vector<P3> verts(static_cast<size_t>(nCage) + nStencils);
    for (int i = 0; i < nCage; ++i)
        for (int k = 0; k < 3; ++k) verts[i].p[k] = t.positions[3 * i + k];

    const int numPtex = ptex.GetNumFaces();
    const int g = std::max(2, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(numPoints) / numPtex))));
    std::vector<float> out(6 * static_cast<size_t>(numPoints));
    int maxCVs = 0;
    for (int ar = 0; ar < table->GetNumPatchArrays(); ++ar) maxCVs = std::max(maxCVs, table->GetNumControlVertices(ar));

    auto evalRange = [&](long begin, long end) {
        std::vector<float> wP(maxCVs), wDu(maxCVs), wDv(maxCVs);
        const long perFace = static_cast<long>(g) * g;
        for (long i = begin; i < end; ++i) {
            const int face = static_cast<int>(i / perFace);
            const long r = i % perFace;
            const float u = static_cast<float>(r % g) / (g - 1), v = static_cast<float>(r / g) / (g - 1);
            float* o = &out[6 * i];
            const Far::PatchMap::Handle* h = patchMap.FindPatch(face % numPtex, u, v);
            if (!h) {
                for (int k = 0; k < 6; ++k) o[k] = 0;
                continue;
            }
            Far::ConstIndexArray cvs = table->GetPatchVertices(*h);
            table->EvaluateBasis(*h, u, v, wP.data(), wDu.data(), wDv.data());
            float P[3] = {0, 0, 0}, du[3] = {0, 0, 0}, dv[3] = {0, 0, 0};
            for (int c = 0; c < cvs.size(); ++c) {
                const float* q = verts[cvs[c]].p;
                for (int k = 0; k < 3; ++k) {
                    P[k] += wP[c] * q[k];
                    du[k] += wDu[c] * q[k];
                    dv[k] += wDv[c] * q[k];
                }
            }
            float n[3] = {du[1] * dv[2] - du[2] * dv[1], du[2] * dv[0] - du[0] * dv[2], du[0] * dv[1] - du[1] * dv[0]};
            const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            const float s = len > 0 ? 1.0f / len : 0.0f;
            for (int k = 0; k < 3; ++k) {
                o[k] = P[k];
                o[3 + k] = n[k] * s;
            }
        }
    };
    auto parallel = [&](long n, const auto& fn) {
        std::vector<std::thread> pool;
        for (int k = 0; k < threads; ++k) pool.emplace_back([&, k] { fn(n * k / threads, n * (k + 1) / threads); });
        for (auto& th : pool) th.join();
    };
    std::vector<double> stencilMs, evalMs;
    for (int r = 0; r < reps + 1; ++r) {
        Clock::time_point s0 = Clock::now();
        // Factorized intermediate levels: stencils only read the cage, so ranges are independent.
        parallel(nStencils, [&](long b, long e) { stencils->UpdateValues(verts.data(), verts.data() + nCage, static_cast<int>(b), static_cast<int>(e)); });
        const double sm = msSince(s0);
        s0 = Clock::now();
        parallel(numPoints, evalRange);
        const double em = msSince(s0);
        if (r > 0) {
            stencilMs.push_back(sm);
            evalMs.push_back(em);
        }
    }
    double check = 0;
    for (long i = 0; i < numPoints; i += 997) check += out[6 * i];
    std::printf("{\"points\":%ld,\"threads\":%d,\"isolation\":%d,\"grid\":%d,\"setupMs\":%.4f,\"stencilMs\":%.4f,\"evaluateMs\":%.4f,\"checksum\":%.6g}\n",
                numPoints, threads, isolation, g, setupMs, median(stencilMs), median(evalMs), check);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) fail("usage: osd_bench uniform TOPO --faces F [--reps N] | evaluate TOPO --points P [--reps N] [--threads T] [--isolation L]");
    const std::string cmd = argv[1];
    const Topo t = readTopo(argv[2]);
    long faces = 0, points = 0;
    int reps = 5, isolation = 6;
    int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    for (int i = 3; i + 1 < argc; i += 2) {
        const std::string k = argv[i];
        const long v = std::atol(argv[i + 1]);
        if (k == "--faces") faces = v;
        else if (k == "--points") points = v;
        else if (k == "--reps") reps = static_cast<int>(std::max(1L, v));
        else if (k == "--threads") threads = static_cast<int>(std::max(1L, v));
        else if (k == "--isolation") isolation = static_cast<int>(std::min(10L, std::max(1L, v)));
        else fail("unknown option " + k);
    }
    if (cmd == "uniform") return uniform(t, std::max(1L, faces), reps);
    if (cmd == "evaluate") return evaluate(t, std::max(1L, points), reps, threads, isolation);
    fail("unknown command " + cmd);
}
