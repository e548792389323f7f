// Build: g++ -O2 -std=c++17 test/conformance/osd_harness.cpp -o build/osd_harness -losdCPU
//
// osd_harness -- conformance / benchmark harness for ccsubdiv, driven by
// Pixar's OpenSubdiv (Far) as the reference implementation.
//
// Reads an OBJ file with the semantics of OpenSubdiv's regression harness
// (v / f / t-tag lines), builds a Far::TopologyRefiner (Catmark) through
// Far::TopologyDescriptor and then:
//
//   osd_harness refine FILE.obj --level N -o OUT.bin [overrides]
//       uniform refinement to level N, double-precision PrimvarRefiner
//       interpolation of positions; writes every level 1..N to OUT.bin
//       (layout below) and one JSON summary line to stdout.
//   osd_harness time FILE.obj --level N [--reps R] [overrides]
//       median timings (R reps after 1 warm-up) of refiner creation,
//       RefineUniform and float PrimvarRefiner interpolation; one JSON line.
//   osd_harness info FILE.obj [overrides]
//       level-0 topology counts and the Sdc options in use; one JSON line.
//   osd_harness limit FILE.obj --grid N -o OUT.bin [--corner-samples C] [--isolation L] [limit options] [overrides]
//       the limit surface by Far::PatchTable (adaptive refinement to isolation
//       level L, Gregory-basis end caps, double precision) sampled on an N x N
//       grid of every ptex face and, with C > 0, at (d, d) from each of its four
//       corners for d = 2^-1 .. 2^-C; writes OUT.bin (layout below) and one JSON line.
//   osd_harness fvar FILE.obj --level N --grid G -o OUT.bin [--fvar M] [--isolation L] [overrides]
//       the face-varying UV channel (OBJ `vt` and per-corner indices): uniform
//       refinement to level N with PrimvarRefinerReal<double>::InterpolateFaceVarying
//       (the value of every face corner of levels 1..N), and the face-varying
//       limit by Far::PatchTable with face-varying patches (considerFVarChannels,
//       generateFVarTables, generateFVarLegacyLinearPatches false, Gregory-basis
//       end caps, double precision; the rest as `limit`) on the same G x G grid
//       of every ptex face, through PatchTable::EvaluateBasisFaceVarying.
//       --fvar M (0..5) overrides the file's facevaryinginterpolateboundary tag
//       (Sdc::Options::FVarLinearInterpolation, same integers).
//   osd_harness plantime FILE.obj [--isolation L] [--reps R] [limit options] [overrides]
//       median timings (R reps after 1 warm-up) of building everything `limit`
//       evaluates with, plus a stencil table for the refined vertices and local
//       points; table sizes in bytes; one JSON line.
//
// Overrides (applied after the file's tags):
//   --boundary none|edge|edge-and-corner   (edge == edge-only)
//   --creasing uniform|chaikin
//   --triangles catmark|smooth
//   --validate          ask the factory for full topology validation
//
// Limit options (modes limit and plantime):
//   --isolation L           adaptive isolation level, default 10; values above
//                           10 (PatchTableFactory's maximum) are clamped to 10
//   --legacy-sharp-corners  PatchTableFactory's legacy sharp patches at smooth
//                           corners (its default, not the true limit surface);
//                           off unless given
//
// Patch table set-up of `limit` and `plantime` (Far, OpenSubdiv 3.5):
//   TopologyRefiner::RefineAdaptive(PatchTableFactory::Options::
//   GetRefineAdaptiveOptions()): isolationLevel L, useSingleCreasePatch false,
//   useInfSharpPatch true, considerFVarChannels false.
//   PatchTableFactory::Options(L): endCapType ENDCAP_GREGORY_BASIS (the most
//   accurate end cap 3.5 offers; BSPLINE_BASIS and BILINEAR_BASIS approximate
//   more coarsely, LEGACY_GREGORY is the 2.x form of the same patch),
//   useInfSharpPatch true, useSingleCreasePatch false, generateAllLevels
//   false, shareEndCapPatchPoints true (default), patch precision double,
//   generateLegacySharpCornerPatches false (unless --legacy-sharp-corners),
//   no varying or face-varying tables.
//   Vertex buffer = all refined vertices (level 0..L, PrimvarRefinerReal<double>)
//   followed by the local points (end-cap points), computed with
//   PatchTable::GetLocalPointStencilTable<double>().
//
// Sampling of `limit`: ptex faces in Far::PtexIndices order (a quad is one
// ptex face; an n-gon, triangles included, is n ptex faces, sub-face i at its
// corner i); per ptex face an N x N grid, v-major: for j in 0..N-1, for i in
// 0..N-1: u = i/(N-1), v = j/(N-1). Each sample: PatchMap::FindPatch(face, u, v),
// PatchTable::EvaluateBasis(handle, u, v, wP, wDu, wDv) on the patch's
// control vertices. EvaluateBasis maps (u,v) into the patch's sub-domain
// (PatchParam::Normalize) and scales the derivative weights by 2^depth, which
// gives derivatives with respect to the ptex face's (u,v) for patches of quad
// faces. For patches of non-quad faces (PatchParam::NonQuadRoot) the sub-face
// covers the ptex face at depth 1, not at depth 0, but the scale is still
// 2^depth: such derivatives come out twice d/du of the ptex face. The harness
// halves them, so du/dv are always d/du and d/dv of the ptex face (checked
// against finite differences).
// normal = normalize(du x dv); the zero vector where |du x dv| <= 1e-6 |du||dv|
// (du, dv parallel or zero; see kNormalSinEps).
// Isolation L bounds the surface's exactness: the regular patches are exact,
// the Gregory end caps (the 2^-L corner of a ptex face at each extraordinary
// vertex) interpolate the exact limit point and tangent plane at the vertex
// only, and semi-sharp creases sharper than L are cut off at level L. At L = 0
// non-quad faces get no patches at all (a warning says so).
//
// `plantime` times, per rep: createMs = TopologyRefinerFactory::Create;
// refineMs = RefineAdaptive; patchTableMs = PatchTableFactory::Create;
// stencilTableMs = StencilTableFactoryReal<double>::Create (INTERPOLATE_VERTEX,
// generateOffsets true, generateIntermediateLevels *true*, maxLevel = the
// refiner's) + AppendLocalPointStencilTable (factorized); totalMs = their sum.
// Intermediate levels are needed because adaptive patches index vertices of
// every level (Osd::Mesh does the same); with generateIntermediateLevels false
// AppendLocalPointStencilTable rejects the base table and returns NULL.
// patchMapMs (PatchMap construction) is reported but not in totalMs.
// patchTableBytes = patch control vertex indices (4 B each) + PatchParams (8 B)
// + sharpness indices (4 B) and values (4 B) + quad offsets and vertex
// valences (4 B; legacy Gregory only, empty here) + the local point stencil
// table; stencilTableBytes = the appended table (refined vertices + local
// points); a stencil table counts sizes (4 B), offsets (4 B), control indices
// (4 B) and weights (8 B, double). Patch array descriptors, vector capacity
// slack and object headers are not counted.
//
// Binary layout of OUT.bin (little-endian, no padding):
//   char[4] "OSDR"; int32 version (=1); int32 numLevels (=N)
//   per level 1..N:
//     int32 level, int32 numVertices, int32 numFaces, int32 numFaceVertexIndices
//     float64[numVertices*3]      positions (x,y,z per vertex)
//     int32[numFaces]             face sizes
//     int32[numFaceVertexIndices] face vertex indices (TopologyLevel::GetFaceVertices)
//     uint8[numFaces]             hole flags (TopologyLevel::IsFaceHole)
//     int32 numEdges
//     int32[numEdges*2]           edge vertices (TopologyLevel::GetEdgeVertices)
//     float32[numEdges]           edge sharpness (TopologyLevel::GetEdgeSharpness)
//     float32[numVertices]        vertex sharpness (TopologyLevel::GetVertexSharpness)
//
// Binary layout of the `limit` OUT.bin (little-endian, no padding):
//   char[4] "OSDL"; int32 version (=2); int32 numPtexFaces; int32 N; int32 C
//   per sample (numPtexFaces*(N*N + 4*C), ptex face by ptex face: the v-major
//   N x N grid, then with --corner-samples C, toward each corner (0,0), (1,0),
//   (1,1), (0,1) in turn the samples at (d, d) from it, d = 2^-1 .. 2^-C):
//     float64[3] P, float64[3] dP/du, float64[3] dP/dv, float64[3] unit normal
//     int8 found     1 if PatchMap::FindPatch found a patch, else 0 (holes,
//                    faces without a limit surface such as boundary faces with
//                    --boundary none); the 12 doubles are then NaN
//     int8 depth     PatchParam::GetDepth() of the patch (counted from the base
//                    face, so >= 1 for sub-faces of non-quads); -1 if not found
//     int8 kind      0 none, 1 regular (PatchDescriptor REGULAR, a B-spline
//                    patch), 2 end cap (GREGORY_BASIS), 3 other patch types
//     int8 boundary  PatchParam::GetBoundary(), the patch's boundary edge mask
//                    (bit k: edge k of the patch is a boundary or infinitely
//                    sharp); 0 if not found
//   100 bytes per sample; files over 2 GiB are refused (exit 2).
//
// Binary layout of the `fvar` OUT.bin (little-endian, no padding):
//   char[4] "OSDF"; int32 version (=1); int32 numLevels (=N); int32 numPtexFaces; int32 G
//   per level 1..N: int32 level, int32 numFaceVertexIndices,
//     float64[numFaceVertexIndices*2]  u, v of each face corner (faces in order,
//                                      TopologyLevel::GetFaceFVarValues)
//   per sample (numPtexFaces*G*G, as in `limit`): float64[2] u, v (NaN if no patch);
//     int8 kind: 0 none, 1 regular face-varying patch, 2 irregular (end cap),
//     3 linear (the channel's patches are QUADS)
//
// Exit status: 0 on success, 2 on any error (one line on stderr).

#include <opensubdiv/far/error.h>
#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTable.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/ptexIndices.h>
#include <opensubdiv/far/stencilTable.h>
#include <opensubdiv/far/stencilTableFactory.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>
#include <opensubdiv/sdc/options.h>
#include <opensubdiv/sdc/types.h>
#include <opensubdiv/version.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <new>
#include <sstream>
#include <string>
#include <vector>

using namespace OpenSubdiv;

namespace {

//------------------------------------------------------------------------------
// Errors
//------------------------------------------------------------------------------

// Any user-facing failure: the message is printed as one line, exit code 2.
struct HarnessError {
    std::string message;
    bool showUsage;
};

[[noreturn]] void fail(const std::string& msg, bool usage = false) {
    throw HarnessError{msg, usage};
}

[[noreturn]] void failAt(const std::string& file, int line, const std::string& msg) {
    fail(file + ":" + std::to_string(line) + ": " + msg);
}

const char* kUsage =
    "usage:\n"
    "  osd_harness refine FILE.obj --level N -o OUT.bin [overrides]\n"
    "  osd_harness time   FILE.obj --level N [--reps R] [overrides]\n"
    "  osd_harness info   FILE.obj [overrides]\n"
    "  osd_harness limit  FILE.obj --grid N -o OUT.bin [--corner-samples C] [--isolation L] [limit options] [overrides]\n"
    "  osd_harness plantime FILE.obj [--isolation L] [--reps R] [limit options] [overrides]\n"
    "  osd_harness fvar   FILE.obj --level N --grid G -o OUT.bin [--fvar 0..5] [--isolation L] [overrides]\n"
    "overrides:\n"
    "  --boundary none|edge|edge-and-corner\n"
    "  --creasing uniform|chaikin\n"
    "  --triangles catmark|smooth\n"
    "  --validate         (full topology validation in the factory)\n"
    "limit options:\n"
    "  --legacy-sharp-corners  (sharp patches at smooth corners, Far's legacy default)\n"
    "--level N is 1..15, R is 1..100000 (default 7, after 1 warm-up),\n"
    "--grid N is 2..1024, --isolation L is 0..15 (default 10; above 10 clamped to 10).\n";

//------------------------------------------------------------------------------
// OpenSubdiv message capture (Far::SetErrorCallback / SetWarningCallback)
//------------------------------------------------------------------------------

std::vector<std::string> g_osdMessages;
bool g_captureMessages = true;

const char* errorTypeName(Far::ErrorType t) {
    switch (t) {
        case Far::FAR_NO_ERROR: return "FAR_NO_ERROR";
        case Far::FAR_FATAL_ERROR: return "FAR_FATAL_ERROR";
        case Far::FAR_INTERNAL_CODING_ERROR: return "FAR_INTERNAL_CODING_ERROR";
        case Far::FAR_CODING_ERROR: return "FAR_CODING_ERROR";
        case Far::FAR_RUNTIME_ERROR: return "FAR_RUNTIME_ERROR";
    }
    return "FAR_UNKNOWN_ERROR";
}

void onOsdError(Far::ErrorType type, const char* msg) {
    if (!g_captureMessages) return;
    std::string s = errorTypeName(type);
    s += " : ";
    s += msg ? msg : "";
    g_osdMessages.push_back(s);
}

void onOsdWarning(const char* msg) {
    if (!g_captureMessages) return;
    g_osdMessages.push_back(msg ? msg : "");
}

//------------------------------------------------------------------------------
// JSON helpers
//------------------------------------------------------------------------------

std::string jsonString(const std::string& s) {
    std::string out = "\"";
    for (unsigned char c : s) {
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            default:
                if (c < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    out += buf;
                } else {
                    out += static_cast<char>(c);
                }
        }
    }
    return out + "\"";
}

template <class T>
std::string jsonIntArray(const std::vector<T>& v) {
    std::string out = "[";
    for (size_t i = 0; i < v.size(); ++i) {
        if (i) out += ",";
        out += std::to_string(v[i]);
    }
    return out + "]";
}

std::string jsonStringArray(const std::vector<std::string>& v) {
    std::string out = "[";
    for (size_t i = 0; i < v.size(); ++i) {
        if (i) out += ",";
        out += jsonString(v[i]);
    }
    return out + "]";
}

std::string jsonMs(double ms) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4f", ms);
    return buf;
}

//------------------------------------------------------------------------------
// OBJ parsing (OpenSubdiv regression-harness semantics)
//------------------------------------------------------------------------------

struct Tag {
    std::string name;
    std::vector<long> ints;
    std::vector<float> floats;
    std::vector<std::string> strings;
    int line = 0;
};

struct Mesh {
    std::vector<double> positions;  // 3 per vertex
    std::vector<int> faceSizes;
    std::vector<int> faceVerts;     // 0-based
    std::vector<int> faceLines;     // source line of each face
    std::vector<Tag> tags;
    std::vector<double> uvs;        // 2 per `vt`
    std::vector<int> faceUVs;       // per face corner, 0-based; -1 where a corner has none
    int numVertices() const { return static_cast<int>(positions.size() / 3); }
    int numFaces() const { return static_cast<int>(faceSizes.size()); }
};

std::vector<std::string> tokenize(const std::string& line) {
    std::vector<std::string> toks;
    size_t i = 0, n = line.size();
    while (i < n) {
        while (i < n && (line[i] == ' ' || line[i] == '\t' || line[i] == '\v' || line[i] == '\f')) ++i;
        if (i >= n) break;
        size_t j = i;
        while (j < n && !(line[j] == ' ' || line[j] == '\t' || line[j] == '\v' || line[j] == '\f')) ++j;
        toks.push_back(line.substr(i, j - i));
        i = j;
    }
    return toks;
}

bool parseLong(const std::string& s, long& out) {
    if (s.empty()) return false;
    errno = 0;
    char* end = nullptr;
    long v = std::strtol(s.c_str(), &end, 10);
    if (errno != 0 || end != s.c_str() + s.size()) return false;
    if (v < INT32_MIN || v > INT32_MAX) return false;
    out = v;
    return true;
}

bool parseDouble(const std::string& s, double& out) {
    if (s.empty()) return false;
    errno = 0;
    char* end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    if (errno == ERANGE && std::isinf(v)) return false;
    if (end != s.c_str() + s.size()) return false;
    out = v;
    return true;
}

bool parseFloat(const std::string& s, float& out) {
    double d;
    if (!parseDouble(s, d)) return false;
    out = static_cast<float>(d);
    return true;
}

Mesh parseObj(const std::string& path) {
    {
        std::error_code ec;
        if (std::filesystem::is_directory(path, ec)) fail(path + ":0: is a directory, not an OBJ file");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path + ":0: cannot open file: " + std::strerror(errno));
    std::stringstream ss;
    ss << in.rdbuf();
    if (in.bad()) fail(path + ":0: error reading file");
    const std::string text = ss.str();

    Mesh m;
    int lineNo = 0;
    size_t pos = 0;
    // Positive face indices may refer to vertices defined later in the file;
    // they are range-checked once all vertices are known.
    while (pos < text.size()) {
        size_t eol = text.find('\n', pos);
        if (eol == std::string::npos) eol = text.size();
        std::string line = text.substr(pos, eol - pos);
        pos = eol + 1;
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        size_t hash = line.find('#');
        if (hash != std::string::npos) line.resize(hash);
        std::vector<std::string> tok = tokenize(line);
        if (tok.empty()) continue;
        const std::string& kw = tok[0];
        if (kw == "v") {
            if (tok.size() < 4) failAt(path, lineNo, "vertex line needs 3 coordinates");
            for (int k = 1; k <= 3; ++k) {
                double d;
                if (!parseDouble(tok[k], d))
                    failAt(path, lineNo, "bad vertex coordinate '" + tok[k] + "'");
                m.positions.push_back(d);
            }
            // Extra values (w, vertex colours) are ignored, as sscanf does in shape_utils.
        } else if (kw == "vt") {
            if (tok.size() < 2) failAt(path, lineNo, "texture coordinate line needs a value");
            for (int k = 1; k <= 2; ++k) {
                double d = 0.0;
                if (k < static_cast<int>(tok.size()) && !parseDouble(tok[k], d))
                    failAt(path, lineNo, "bad texture coordinate '" + tok[k] + "'");
                m.uvs.push_back(d);
            }
        } else if (kw == "f") {
            if (tok.size() < 4) failAt(path, lineNo, "face needs at least 3 vertices");
            const int nvSoFar = m.numVertices();
            for (size_t k = 1; k < tok.size(); ++k) {
                const std::string& t = tok[k];
                std::vector<std::string> parts;
                size_t a = 0;
                while (true) {
                    size_t b = t.find('/', a);
                    if (b == std::string::npos) { parts.push_back(t.substr(a)); break; }
                    parts.push_back(t.substr(a, b - a));
                    a = b + 1;
                }
                bool ok = parts.size() >= 1 && parts.size() <= 3;
                long vi = 0, dummy = 0;
                if (ok) ok = parseLong(parts[0], vi) && vi != 0;
                if (ok && parts.size() == 2) ok = parseLong(parts[1], dummy);  // a/b
                if (ok && parts.size() == 3) {
                    ok = parseLong(parts[2], dummy);                          // a/b/c, a//c
                    if (ok && !parts[1].empty()) ok = parseLong(parts[1], dummy);
                }
                if (!ok) failAt(path, lineNo, "bad face vertex '" + t + "'");
                {
                    long ti = 0;
                    int uvIdx = -1;
                    if (parts.size() >= 2 && !parts[1].empty() && parseLong(parts[1], ti) && ti != 0) {
                        const int nuv = static_cast<int>(m.uvs.size() / 2);
                        uvIdx = ti < 0 ? nuv + static_cast<int>(ti) : static_cast<int>(ti - 1);
                        if (uvIdx < 0) failAt(path, lineNo, "texture index " + std::to_string(ti) + " out of range");
                    }
                    m.faceUVs.push_back(uvIdx);
                }
                int idx;
                if (vi < 0) {
                    idx = nvSoFar + static_cast<int>(vi);
                    if (idx < 0)
                        failAt(path, lineNo, "negative face index " + std::to_string(vi) +
                                             " refers before the first vertex");
                } else {
                    idx = static_cast<int>(vi - 1);
                }
                m.faceVerts.push_back(idx);
            }
            m.faceSizes.push_back(static_cast<int>(tok.size() - 1));
            m.faceLines.push_back(lineNo);
        } else if (kw == "t") {
            // t NAME nints/nfloats/nstrings ints... floats... strings...
            if (tok.size() < 3) failAt(path, lineNo, "tag needs a name and nints/nfloats/nstrings");
            Tag tag;
            tag.name = tok[1];
            tag.line = lineNo;
            long cnt[3];
            {
                std::vector<std::string> parts;
                size_t a = 0;
                const std::string& t = tok[2];
                while (true) {
                    size_t b = t.find('/', a);
                    if (b == std::string::npos) { parts.push_back(t.substr(a)); break; }
                    parts.push_back(t.substr(a, b - a));
                    a = b + 1;
                }
                bool ok = parts.size() == 3;
                for (int k = 0; ok && k < 3; ++k) ok = parseLong(parts[k], cnt[k]) && cnt[k] >= 0;
                if (!ok) failAt(path, lineNo, "bad tag argument counts '" + t + "' (expected nints/nfloats/nstrings)");
            }
            size_t need = 3 + static_cast<size_t>(cnt[0]) + static_cast<size_t>(cnt[1]) +
                          static_cast<size_t>(cnt[2]);
            if (tok.size() != need)
                failAt(path, lineNo, "tag '" + tag.name + "' declares " + std::to_string(need - 3) +
                                     " arguments but has " + std::to_string(tok.size() - 3));
            size_t k = 3;
            for (long i = 0; i < cnt[0]; ++i, ++k) {
                long v;
                if (!parseLong(tok[k], v)) failAt(path, lineNo, "bad integer tag argument '" + tok[k] + "'");
                tag.ints.push_back(v);
            }
            for (long i = 0; i < cnt[1]; ++i, ++k) {
                float v;
                if (!parseFloat(tok[k], v)) failAt(path, lineNo, "bad float tag argument '" + tok[k] + "'");
                tag.floats.push_back(v);
            }
            for (long i = 0; i < cnt[2]; ++i, ++k) tag.strings.push_back(tok[k]);
            m.tags.push_back(std::move(tag));
        }
        // All other statements (vt, vn, s, g, o, usemtl, mtllib, ...) are ignored.
    }

    const int nv = m.numVertices();
    for (int f = 0, ofs = 0; f < m.numFaces(); ++f) {
        for (int j = 0; j < m.faceSizes[f]; ++j, ++ofs) {
            if (m.faceVerts[ofs] >= nv)
                failAt(path, m.faceLines[f], "face index " + std::to_string(m.faceVerts[ofs] + 1) +
                                             " out of range (" + std::to_string(nv) + " vertices)");
        }
    }
    if (nv == 0) fail(path + ":" + std::to_string(lineNo) + ": no vertices");
    if (m.numFaces() == 0) fail(path + ":" + std::to_string(lineNo) + ": no faces");
    return m;
}

//------------------------------------------------------------------------------
// Tags -> Sdc options and TopologyDescriptor arrays
//------------------------------------------------------------------------------

struct Overrides {
    bool hasBoundary = false, hasCreasing = false, hasTriangles = false;
    Sdc::Options::VtxBoundaryInterpolation boundary = Sdc::Options::VTX_BOUNDARY_EDGE_ONLY;
    Sdc::Options::CreasingMethod creasing = Sdc::Options::CREASE_UNIFORM;
    Sdc::Options::TriangleSubdivision triangles = Sdc::Options::TRI_SUB_CATMARK;
    bool validate = false;
    int fvar = -1;  // --fvar 0..5, -1: the file's tag (or Sdc's default)
};

struct Setup {
    Sdc::Options sdc;
    std::vector<int> creasePairs;
    std::vector<float> creaseWeights;
    std::vector<int> cornerVerts;
    std::vector<float> cornerWeights;
    std::vector<int> holes;
    std::vector<std::string> ignoredTags;
    Far::TopologyDescriptor desc;
};

void buildSetup(const std::string& path, const Mesh& m, const Overrides& ov, Setup& s) {
    // Defaults of far_utils.h GetSdcOptions: edge-only, uniform, catmark triangles.
    s.sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
    s.sdc.SetCreasingMethod(Sdc::Options::CREASE_UNIFORM);
    s.sdc.SetTriangleSubdivision(Sdc::Options::TRI_SUB_CATMARK);

    const int nv = m.numVertices();
    const int nf = m.numFaces();
    for (const Tag& t : m.tags) {
        if (t.name == "crease") {
            if (t.ints.size() % 2 != 0)
                failAt(path, t.line, "crease tag needs an even number of vertex indices");
            size_t npairs = t.ints.size() / 2;
            if (npairs == 0) continue;
            if (t.floats.size() != 1 && t.floats.size() != npairs)
                failAt(path, t.line, "crease tag needs 1 sharpness or 1 per vertex pair");
            for (size_t p = 0; p < npairs; ++p) {
                long a = t.ints[2 * p], b = t.ints[2 * p + 1];
                // Out-of-range indices would make Far read out of bounds: reject here.
                if (a < 0 || a >= nv || b < 0 || b >= nv)
                    failAt(path, t.line, "crease vertex index out of range (" + std::to_string(a) + ", " +
                                         std::to_string(b) + "), " + std::to_string(nv) + " vertices");
                float w = t.floats.size() == 1 ? t.floats[0] : t.floats[p];
                s.creasePairs.push_back(static_cast<int>(a));
                s.creasePairs.push_back(static_cast<int>(b));
                s.creaseWeights.push_back(std::max(0.0f, w));
            }
        } else if (t.name == "corner") {
            if (t.ints.empty()) continue;
            if (t.floats.size() != 1 && t.floats.size() != t.ints.size())
                failAt(path, t.line, "corner tag needs 1 sharpness or 1 per vertex");
            for (size_t i = 0; i < t.ints.size(); ++i) {
                // Range is checked (and reported as a warning) by Far's factory.
                float w = t.floats.size() == 1 ? t.floats[0] : t.floats[i];
                s.cornerVerts.push_back(static_cast<int>(t.ints[i]));
                s.cornerWeights.push_back(std::max(0.0f, w));
            }
        } else if (t.name == "hole") {
            for (long f : t.ints) {
                if (f < 0 || f >= nf)
                    failAt(path, t.line, "hole face index " + std::to_string(f) + " out of range (" +
                                         std::to_string(nf) + " faces)");
                s.holes.push_back(static_cast<int>(f));
            }
        } else if (t.name == "interpolateboundary") {
            if (t.ints.size() != 1) failAt(path, t.line, "interpolateboundary tag expects 1 integer");
            switch (t.ints[0]) {
                case 0: s.sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_NONE); break;
                case 1: s.sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER); break;
                case 2: s.sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY); break;
                default:
                    failAt(path, t.line, "interpolateboundary must be 0, 1 or 2 (got " +
                                         std::to_string(t.ints[0]) + ")");
            }
        } else if (t.name == "facevaryinginterpolateboundary") {
            if (t.ints.size() != 1 || t.ints[0] < 0 || t.ints[0] > 5)
                failAt(path, t.line, "facevaryinginterpolateboundary expects 1 integer 0..5");
            s.sdc.SetFVarLinearInterpolation(static_cast<Sdc::Options::FVarLinearInterpolation>(t.ints[0]));
        } else if (t.name == "creasemethod") {
            if (t.strings.empty()) failAt(path, t.line, "creasemethod tag expects a string");
            if (t.strings[0] == "normal") s.sdc.SetCreasingMethod(Sdc::Options::CREASE_UNIFORM);
            else if (t.strings[0] == "chaikin") s.sdc.SetCreasingMethod(Sdc::Options::CREASE_CHAIKIN);
            else failAt(path, t.line, "creasemethod must be 'normal' or 'chaikin' (got '" + t.strings[0] + "')");
        } else if (t.name == "smoothtriangles") {
            if (t.strings.empty()) failAt(path, t.line, "smoothtriangles tag expects a string");
            if (t.strings[0] == "catmark") s.sdc.SetTriangleSubdivision(Sdc::Options::TRI_SUB_CATMARK);
            else if (t.strings[0] == "smooth") s.sdc.SetTriangleSubdivision(Sdc::Options::TRI_SUB_SMOOTH);
            else failAt(path, t.line, "smoothtriangles must be 'catmark' or 'smooth' (got '" + t.strings[0] + "')");
        } else {
            s.ignoredTags.push_back(t.name);
        }
    }
    if (ov.hasBoundary) s.sdc.SetVtxBoundaryInterpolation(ov.boundary);
    if (ov.hasCreasing) s.sdc.SetCreasingMethod(ov.creasing);
    if (ov.hasTriangles) s.sdc.SetTriangleSubdivision(ov.triangles);
    if (ov.fvar >= 0) s.sdc.SetFVarLinearInterpolation(static_cast<Sdc::Options::FVarLinearInterpolation>(ov.fvar));

    Far::TopologyDescriptor& d = s.desc;
    d.numVertices = nv;
    d.numFaces = nf;
    d.numVertsPerFace = m.faceSizes.data();
    d.vertIndicesPerFace = m.faceVerts.data();
    d.numCreases = static_cast<int>(s.creaseWeights.size());
    d.creaseVertexIndexPairs = s.creasePairs.empty() ? nullptr : s.creasePairs.data();
    d.creaseWeights = s.creaseWeights.empty() ? nullptr : s.creaseWeights.data();
    d.numCorners = static_cast<int>(s.cornerWeights.size());
    d.cornerVertexIndices = s.cornerVerts.empty() ? nullptr : s.cornerVerts.data();
    d.cornerWeights = s.cornerWeights.empty() ? nullptr : s.cornerWeights.data();
    d.numHoles = static_cast<int>(s.holes.size());
    d.holeIndices = s.holes.empty() ? nullptr : s.holes.data();
    d.isLeftHanded = false;  // faces keep the file's winding
}

const char* boundaryName(Sdc::Options::VtxBoundaryInterpolation b) {
    switch (b) {
        case Sdc::Options::VTX_BOUNDARY_NONE: return "none";
        case Sdc::Options::VTX_BOUNDARY_EDGE_ONLY: return "edge-only";
        case Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER: return "edge-and-corner";
    }
    return "unknown";
}
const char* creasingName(Sdc::Options::CreasingMethod c) {
    return c == Sdc::Options::CREASE_CHAIKIN ? "chaikin" : "uniform";
}
const char* trianglesName(Sdc::Options::TriangleSubdivision t) {
    return t == Sdc::Options::TRI_SUB_SMOOTH ? "smooth" : "catmark";
}
const char* fvarName(Sdc::Options::FVarLinearInterpolation f) {
    switch (f) {
        case Sdc::Options::FVAR_LINEAR_NONE: return "none";
        case Sdc::Options::FVAR_LINEAR_CORNERS_ONLY: return "corners-only";
        case Sdc::Options::FVAR_LINEAR_CORNERS_PLUS1: return "corners-plus1";
        case Sdc::Options::FVAR_LINEAR_CORNERS_PLUS2: return "corners-plus2";
        case Sdc::Options::FVAR_LINEAR_BOUNDARIES: return "boundaries";
        case Sdc::Options::FVAR_LINEAR_ALL: return "all";
    }
    return "unknown";
}

std::string sdcJson(const Sdc::Options& o) {
    std::string s = "{\"scheme\":\"catmark\"";
    s += ",\"boundary\":" + jsonString(boundaryName(o.GetVtxBoundaryInterpolation()));
    s += ",\"creasing\":" + jsonString(creasingName(o.GetCreasingMethod()));
    s += ",\"triangles\":" + jsonString(trianglesName(o.GetTriangleSubdivision()));
    s += ",\"fvarLinear\":" + jsonString(fvarName(o.GetFVarLinearInterpolation()));
    return s + "}";
}

typedef Far::TopologyRefinerFactory<Far::TopologyDescriptor> Factory;

Far::TopologyRefiner* createRefiner(const Setup& s, bool validate) {
    Factory::Options fo(Sdc::SCHEME_CATMARK, s.sdc);
    fo.validateFullTopology = validate ? 1 : 0;
    return Factory::Create(s.desc, fo);
}

[[noreturn]] void failCreate(const std::string& path) {
    std::string msg = path + ":0: OpenSubdiv could not create the topology refiner";
    for (const std::string& w : g_osdMessages) msg += "; " + w;
    fail(msg);
}

//------------------------------------------------------------------------------
// Primvar types for PrimvarRefiner
//------------------------------------------------------------------------------

struct PointD {
    double p[3];
    void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0.0; }
    void AddWithWeight(const PointD& src, double w) {
        p[0] += w * src.p[0];
        p[1] += w * src.p[1];
        p[2] += w * src.p[2];
    }
};

struct PointF {
    float p[3];
    void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0.0f; }
    void AddWithWeight(const PointF& src, float w) {
        p[0] += w * src.p[0];
        p[1] += w * src.p[1];
        p[2] += w * src.p[2];
    }
};

//------------------------------------------------------------------------------
// Binary writer (little-endian)
//------------------------------------------------------------------------------

struct ByteWriter {
    std::vector<uint8_t> buf;
    template <class T>
    void put(T v) {
        uint8_t b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));
        buf.insert(buf.end(), b, b + sizeof(T));
    }
    template <class T>
    void putArray(const T* data, size_t n) {
        const uint8_t* b = reinterpret_cast<const uint8_t*>(data);
        buf.insert(buf.end(), b, b + n * sizeof(T));
    }
};

bool hostIsLittleEndian() {
    const uint32_t one = 1;
    uint8_t b;
    std::memcpy(&b, &one, 1);
    return b == 1;
}

//------------------------------------------------------------------------------
// Modes
//------------------------------------------------------------------------------

struct Args {
    std::string mode;
    std::string file;
    std::string out;
    int level = -1;
    int reps = 7;
    bool hasReps = false;
    int grid = -1;
    int cornerSamples = 0;
    int isolation = 10;
    bool legacySharpCorners = false;
    Overrides ov;
};

int modeRefine(const Args& a) {
    Mesh m = parseObj(a.file);
    Setup s;
    buildSetup(a.file, m, a.ov, s);

    std::unique_ptr<Far::TopologyRefiner> refiner(createRefiner(s, a.ov.validate));
    if (!refiner) failCreate(a.file);

    Far::TopologyRefiner::UniformOptions uo(a.level);
    uo.fullTopologyInLastLevel = true;  // edges of the last level are written
    refiner->RefineUniform(uo);
    if (refiner->GetMaxLevel() != a.level)
        fail(a.file + ":0: RefineUniform reached level " + std::to_string(refiner->GetMaxLevel()) +
             " instead of " + std::to_string(a.level));

    std::vector<PointD> verts(static_cast<size_t>(refiner->GetNumVerticesTotal()));
    const int nv0 = refiner->GetLevel(0).GetNumVertices();
    for (int i = 0; i < nv0; ++i)
        for (int k = 0; k < 3; ++k) verts[i].p[k] = m.positions[3 * i + k];

    Far::PrimvarRefinerReal<double> primvar(*refiner);
    std::vector<size_t> levelOffset(a.level + 1, 0);
    {
        PointD* src = verts.data();
        size_t ofs = 0;
        for (int l = 1; l <= a.level; ++l) {
            ofs += refiner->GetLevel(l - 1).GetNumVertices();
            levelOffset[l] = ofs;
            PointD* dst = verts.data() + ofs;
            primvar.Interpolate(l, src, dst);
            src = dst;
        }
    }

    ByteWriter w;
    w.buf.reserve(1 << 20);
    w.putArray("OSDR", 4);
    w.put<int32_t>(1);
    w.put<int32_t>(a.level);
    std::vector<int> vcounts, fcounts, ecounts;
    for (int l = 1; l <= a.level; ++l) {
        const Far::TopologyLevel& L = refiner->GetLevel(l);
        const int nv = L.GetNumVertices(), nf = L.GetNumFaces(), ne = L.GetNumEdges();
        const int nfv = L.GetNumFaceVertices();
        vcounts.push_back(nv);
        fcounts.push_back(nf);
        ecounts.push_back(ne);
        w.put<int32_t>(l);
        w.put<int32_t>(nv);
        w.put<int32_t>(nf);
        w.put<int32_t>(nfv);
        const PointD* p = verts.data() + levelOffset[l];
        for (int i = 0; i < nv; ++i)
            for (int k = 0; k < 3; ++k) w.put<double>(p[i].p[k]);
        for (int f = 0; f < nf; ++f) w.put<int32_t>(L.GetFaceVertices(f).size());
        int written = 0;
        for (int f = 0; f < nf; ++f) {
            Far::ConstIndexArray fv = L.GetFaceVertices(f);
            for (int j = 0; j < fv.size(); ++j) w.put<int32_t>(fv[j]);
            written += fv.size();
        }
        if (written != nfv) fail(a.file + ":0: internal error: face-vertex count mismatch at level " + std::to_string(l));
        for (int f = 0; f < nf; ++f) w.put<uint8_t>(L.IsFaceHole(f) ? 1 : 0);
        w.put<int32_t>(ne);
        for (int e = 0; e < ne; ++e) {
            Far::ConstIndexArray ev = L.GetEdgeVertices(e);
            w.put<int32_t>(ev[0]);
            w.put<int32_t>(ev[1]);
        }
        for (int e = 0; e < ne; ++e) w.put<float>(L.GetEdgeSharpness(e));
        for (int v = 0; v < nv; ++v) w.put<float>(L.GetVertexSharpness(v));
    }

    {
        std::ofstream out(a.out, std::ios::binary | std::ios::trunc);
        if (!out) fail(a.out + ":0: cannot open output file for writing: " + std::strerror(errno));
        out.write(reinterpret_cast<const char*>(w.buf.data()), static_cast<std::streamsize>(w.buf.size()));
        out.close();
        if (!out) {
            std::remove(a.out.c_str());
            fail(a.out + ":0: error writing output file");
        }
    }

    std::string j = "{\"levels\":" + std::to_string(a.level);
    j += ",\"vertices\":" + jsonIntArray(vcounts);
    j += ",\"faces\":" + jsonIntArray(fcounts);
    j += ",\"edges\":" + jsonIntArray(ecounts);
    j += ",\"warnings\":" + jsonStringArray(g_osdMessages);
    j += ",\"ignoredTags\":" + jsonStringArray(s.ignoredTags);
    j += ",\"sdc\":" + sdcJson(refiner->GetSchemeOptions());
    j += ",\"bytes\":" + std::to_string(w.buf.size());
    j += "}";
    std::printf("%s\n", j.c_str());
    return 0;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int modeTime(const Args& a) {
    Mesh m = parseObj(a.file);
    Setup s;
    buildSetup(a.file, m, a.ov, s);

    // Float positions, as a typical user holds them.
    std::vector<float> posF(m.positions.begin(), m.positions.end());

    typedef std::chrono::steady_clock Clock;
    auto ms = [](Clock::time_point t0, Clock::time_point t1) {
        return std::chrono::duration<double, std::milli>(t1 - t0).count();
    };

    std::vector<double> tCreate, tRefine, tInterp, tTotal;
    int lastV = 0, lastF = 0, lastE = 0;
    volatile float sink = 0.0f;
    std::vector<std::string> firstMessages;
    for (int rep = 0; rep < a.reps + 1; ++rep) {
        Clock::time_point t0 = Clock::now();
        Far::TopologyRefiner* r = createRefiner(s, a.ov.validate);
        Clock::time_point t1 = Clock::now();
        if (!r) failCreate(a.file);
        std::unique_ptr<Far::TopologyRefiner> refiner(r);

        Far::TopologyRefiner::UniformOptions uo(a.level);
        uo.fullTopologyInLastLevel = true;  // same topology as `refine` builds
        refiner->RefineUniform(uo);
        Clock::time_point t2 = Clock::now();

        std::vector<PointF> verts(static_cast<size_t>(refiner->GetNumVerticesTotal()));
        std::memcpy(verts.data(), posF.data(), posF.size() * sizeof(float));
        Far::PrimvarRefiner primvar(*refiner);
        PointF* src = verts.data();
        for (int l = 1; l <= a.level; ++l) {
            PointF* dst = src + refiner->GetLevel(l - 1).GetNumVertices();
            primvar.Interpolate(l, src, dst);
            src = dst;
        }
        Clock::time_point t3 = Clock::now();
        sink = sink + verts.back().p[0];

        const Far::TopologyLevel& L = refiner->GetLevel(a.level);
        lastV = L.GetNumVertices();
        lastF = L.GetNumFaces();
        lastE = L.GetNumEdges();
        if (rep == 0) {
            firstMessages = g_osdMessages;  // report the warm-up's messages only
            g_captureMessages = false;
            continue;
        }
        tCreate.push_back(ms(t0, t1));
        tRefine.push_back(ms(t1, t2));
        tInterp.push_back(ms(t2, t3));
        tTotal.push_back(ms(t0, t3));
    }
    (void)sink;

    std::string j = "{\"file\":" + jsonString(a.file);
    j += ",\"level\":" + std::to_string(a.level);
    j += ",\"createMs\":" + jsonMs(median(tCreate));
    j += ",\"refineMs\":" + jsonMs(median(tRefine));
    j += ",\"interpolateMs\":" + jsonMs(median(tInterp));
    j += ",\"totalMs\":" + jsonMs(median(tTotal));
    j += ",\"minTotalMs\":" + jsonMs(*std::min_element(tTotal.begin(), tTotal.end()));
    j += ",\"vertices\":" + std::to_string(lastV);
    j += ",\"faces\":" + std::to_string(lastF);
    j += ",\"edges\":" + std::to_string(lastE);
    j += ",\"reps\":" + std::to_string(a.reps);
    j += ",\"warmup\":1,\"precision\":\"float\",\"fullTopologyInLastLevel\":true";
    j += ",\"osdVersion\":" + std::to_string(OPENSUBDIV_VERSION_NUMBER);
    j += ",\"warnings\":" + jsonStringArray(firstMessages);
    j += "}";
    std::printf("%s\n", j.c_str());
    return 0;
}

int modeInfo(const Args& a) {
    Mesh m = parseObj(a.file);
    Setup s;
    buildSetup(a.file, m, a.ov, s);

    std::unique_ptr<Far::TopologyRefiner> refiner(createRefiner(s, a.ov.validate));
    if (!refiner) failCreate(a.file);
    const Far::TopologyLevel& L = refiner->GetLevel(0);

    const int nv = L.GetNumVertices(), nf = L.GetNumFaces(), ne = L.GetNumEdges();
    int boundaryEdges = 0, nonManifoldEdges = 0, edgesOver2Faces = 0;
    int semiSharpEdges = 0, infSharpEdges = 0;
    for (int e = 0; e < ne; ++e) {
        int nef = L.GetEdgeFaces(e).size();
        if (nef == 1) ++boundaryEdges;
        if (nef > 2) ++edgesOver2Faces;
        if (L.IsEdgeNonManifold(e)) ++nonManifoldEdges;
        if (L.IsEdgeSemiSharp(e)) ++semiSharpEdges;
        if (L.IsEdgeInfSharp(e)) ++infSharpEdges;
    }
    // Edges with v0 == v1 (from faces that repeat a vertex consecutively) and
    // 2-face edges whose faces traverse them in the same direction; Far tags
    // both as non-manifold.
    int degenerateEdges = 0, inconsistentEdges = 0;
    {
        std::vector<int> forward(ne, 0), backward(ne, 0);
        for (int f = 0; f < nf; ++f) {
            Far::ConstIndexArray fv = L.GetFaceVertices(f);
            Far::ConstIndexArray fe = L.GetFaceEdges(f);
            for (int j = 0; j < fe.size(); ++j) {
                if (L.GetEdgeVertices(fe[j])[0] == fv[j]) ++forward[fe[j]];
                else ++backward[fe[j]];
            }
        }
        for (int e = 0; e < ne; ++e) {
            Far::ConstIndexArray ev = L.GetEdgeVertices(e);
            if (ev[0] == ev[1]) ++degenerateEdges;
            else if (L.GetEdgeFaces(e).size() == 2 && (forward[e] == 2 || backward[e] == 2)) ++inconsistentEdges;
        }
    }
    int nonManifoldVerts = 0, boundaryVerts = 0, unusedVerts = 0, irregularVerts = 0;
    int semiSharpVerts = 0, infSharpVerts = 0, maxValence = 0;
    std::map<int, int> rules;
    for (int v = 0; v < nv; ++v) {
        if (L.IsVertexNonManifold(v)) ++nonManifoldVerts;
        if (L.IsVertexBoundary(v)) ++boundaryVerts;
        if (L.GetVertexFaces(v).size() == 0) ++unusedVerts;
        if (!L.IsVertexValenceRegular(v)) ++irregularVerts;
        if (L.IsVertexSemiSharp(v)) ++semiSharpVerts;
        if (L.IsVertexInfSharp(v)) ++infSharpVerts;
        maxValence = std::max(maxValence, static_cast<int>(L.GetVertexEdges(v).size()));
        rules[static_cast<int>(L.GetVertexRule(v))]++;
    }
    int holes = 0;
    std::map<int, int> faceSizes;
    for (int f = 0; f < nf; ++f) {
        if (L.IsFaceHole(f)) ++holes;
        faceSizes[L.GetFaceVertices(f).size()]++;
    }

    auto ruleName = [](int r) -> const char* {
        switch (r) {
            case Sdc::Crease::RULE_UNKNOWN: return "unknown";
            case Sdc::Crease::RULE_SMOOTH: return "smooth";
            case Sdc::Crease::RULE_DART: return "dart";
            case Sdc::Crease::RULE_CREASE: return "crease";
            case Sdc::Crease::RULE_CORNER: return "corner";
        }
        return "mixed";
    };

    std::string j = "{\"file\":" + jsonString(a.file);
    j += ",\"numVertices\":" + std::to_string(nv);
    j += ",\"numFaces\":" + std::to_string(nf);
    j += ",\"numEdges\":" + std::to_string(ne);
    j += ",\"numFaceVertices\":" + std::to_string(L.GetNumFaceVertices());
    j += ",\"boundaryEdges\":" + std::to_string(boundaryEdges);
    j += ",\"edgesWithMoreThan2Faces\":" + std::to_string(edgesOver2Faces);
    j += ",\"nonManifoldEdges\":" + std::to_string(nonManifoldEdges);
    j += ",\"degenerateEdges\":" + std::to_string(degenerateEdges);
    j += ",\"inconsistentlyOrientedEdges\":" + std::to_string(inconsistentEdges);
    j += ",\"nonManifoldVertices\":" + std::to_string(nonManifoldVerts);
    j += ",\"boundaryVertices\":" + std::to_string(boundaryVerts);
    j += ",\"unusedVertices\":" + std::to_string(unusedVerts);
    j += ",\"irregularVertices\":" + std::to_string(irregularVerts);
    j += ",\"maxValence\":" + std::to_string(maxValence);
    j += ",\"holeFaces\":" + std::to_string(holes);
    j += ",\"semiSharpEdges\":" + std::to_string(semiSharpEdges);
    j += ",\"infSharpEdges\":" + std::to_string(infSharpEdges);
    j += ",\"semiSharpVertices\":" + std::to_string(semiSharpVerts);
    j += ",\"infSharpVertices\":" + std::to_string(infSharpVerts);
    j += ",\"creaseTagEdges\":" + std::to_string(s.creaseWeights.size());
    j += ",\"cornerTagVertices\":" + std::to_string(s.cornerWeights.size());
    j += ",\"faceSizes\":{";
    bool first = true;
    for (auto& kv : faceSizes) {
        if (!first) j += ",";
        first = false;
        j += "\"" + std::to_string(kv.first) + "\":" + std::to_string(kv.second);
    }
    j += "},\"vertexRules\":{";
    first = true;
    for (auto& kv : rules) {
        if (!first) j += ",";
        first = false;
        j += jsonString(ruleName(kv.first)) + ":" + std::to_string(kv.second);
    }
    j += "}";
    j += ",\"sdc\":" + sdcJson(refiner->GetSchemeOptions());
    j += ",\"warnings\":" + jsonStringArray(g_osdMessages);
    j += ",\"ignoredTags\":" + jsonStringArray(s.ignoredTags);
    j += "}";
    std::printf("%s\n", j.c_str());
    return 0;
}

//------------------------------------------------------------------------------
// Adaptive refinement and patch table (modes limit and plantime)
//------------------------------------------------------------------------------

// PatchTableFactory::Options::maxIsolationLevel is documented as "max. 10";
// AdaptiveOptions holds 4 bits (0..15) but patch tables stop at 10.
const int kMaxIsolation = 10;

int effectiveIsolation(int requested, std::vector<std::string>& notes) {
    if (requested > kMaxIsolation) {
        notes.push_back("isolation " + std::to_string(requested) + " clamped to " +
                        std::to_string(kMaxIsolation) + " (PatchTableFactory maximum)");
        return kMaxIsolation;
    }
    return requested;
}

Far::PatchTableFactory::Options limitPatchOptions(int isolation, bool legacySharpCorners) {
    typedef Far::PatchTableFactory::Options PO;
    PO po(static_cast<unsigned int>(isolation));
    po.SetEndCapType(PO::ENDCAP_GREGORY_BASIS);
    po.useInfSharpPatch = true;
    po.useSingleCreasePatch = false;
    po.generateAllLevels = false;
    po.shareEndCapPatchPoints = true;  // the default
    po.SetPatchPrecision<double>();
    po.generateVaryingTables = false;
    po.generateVaryingLocalPoints = false;
    po.generateFVarTables = false;
    po.generateLegacySharpCornerPatches = legacySharpCorners ? 1 : 0;
    return po;
}

Far::TopologyRefiner::AdaptiveOptions limitAdaptiveOptions(const Far::PatchTableFactory::Options& po) {
    Far::TopologyRefiner::AdaptiveOptions ao = po.GetRefineAdaptiveOptions();
    ao.useSingleCreasePatch = false;
    ao.useInfSharpPatch = true;
    ao.considerFVarChannels = false;
    return ao;
}

const char* patchTypeName(Far::PatchDescriptor::Type t) {
    switch (t) {
        case Far::PatchDescriptor::NON_PATCH: return "NON_PATCH";
        case Far::PatchDescriptor::POINTS: return "POINTS";
        case Far::PatchDescriptor::LINES: return "LINES";
        case Far::PatchDescriptor::QUADS: return "QUADS";
        case Far::PatchDescriptor::TRIANGLES: return "TRIANGLES";
        case Far::PatchDescriptor::LOOP: return "LOOP";
        case Far::PatchDescriptor::REGULAR: return "REGULAR";
        case Far::PatchDescriptor::GREGORY: return "GREGORY";
        case Far::PatchDescriptor::GREGORY_BOUNDARY: return "GREGORY_BOUNDARY";
        case Far::PatchDescriptor::GREGORY_BASIS: return "GREGORY_BASIS";
        case Far::PatchDescriptor::GREGORY_TRIANGLE: return "GREGORY_TRIANGLE";
    }
    return "UNKNOWN";
}

// Sample kinds in the `limit` output.
enum SampleKind { KIND_NONE = 0, KIND_REGULAR = 1, KIND_END_CAP = 2, KIND_OTHER = 3 };

int sampleKind(Far::PatchDescriptor::Type t) {
    if (t == Far::PatchDescriptor::REGULAR) return KIND_REGULAR;
    if (t == Far::PatchDescriptor::GREGORY_BASIS) return KIND_END_CAP;
    return KIND_OTHER;
}

std::string patchesByTypeJson(const Far::PatchTable& t) {
    std::map<std::string, int> counts;
    for (int a = 0; a < t.GetNumPatchArrays(); ++a)
        counts[patchTypeName(t.GetPatchArrayDescriptor(a).GetType())] += t.GetNumPatches(a);
    std::string j = "{";
    bool first = true;
    for (auto& kv : counts) {
        if (!first) j += ",";
        first = false;
        j += jsonString(kv.first) + ":" + std::to_string(kv.second);
    }
    return j + "}";
}

[[noreturn]] void failPatchTable(const std::string& path, const std::string& what) {
    std::string msg = path + ":0: " + what;
    for (const std::string& w : g_osdMessages) msg += "; " + w;
    fail(msg);
}

template <class REAL>
size_t stencilTableBytes(const Far::StencilTableReal<REAL>* st) {
    if (!st) return 0;
    return st->GetSizes().size() * sizeof(int) + st->GetOffsets().size() * sizeof(Far::Index) +
           st->GetControlIndices().size() * sizeof(Far::Index) + st->GetWeights().size() * sizeof(REAL);
}

// Bytes of the patch table's public arrays: patch control vertex indices,
// patch params, sharpness indices and values, quad offsets and vertex valences
// (legacy Gregory only, empty here) and the local point stencil table.
size_t patchTableBytes(const Far::PatchTable& t) {
    return t.GetPatchControlVerticesTable().size() * sizeof(Far::Index) +
           t.GetPatchParamTable().size() * sizeof(Far::PatchParam) +
           t.GetSharpnessIndexTable().size() * sizeof(Far::Index) +
           t.GetSharpnessValues().size() * sizeof(float) +
           t.GetQuadOffsetsTable().size() * sizeof(unsigned int) +
           t.GetVertexValenceTable().size() * sizeof(Far::Index) +
           stencilTableBytes(t.GetLocalPointStencilTable<double>());
}

// du and dv closer to parallel than this (sine of their angle) give a zero
// normal. Where the limit tangents are collinear (smooth boundary corners,
// some valence-2 and non-manifold vertices) |du x dv| / (|du||dv|) comes out
// as rounding noise, 1e-16..1e-8 on the shapes of the conformance set, while
// genuine angles start near 1e-3 (high-valence vertices).
const double kNormalSinEps = 1e-6;

int modeLimit(const Args& a) {
    typedef std::chrono::steady_clock Clock;
    auto ms = [](Clock::time_point t0, Clock::time_point t1) {
        return std::chrono::duration<double, std::milli>(t1 - t0).count();
    };
    Mesh m = parseObj(a.file);
    Setup s;
    buildSetup(a.file, m, a.ov, s);
    std::vector<std::string> notes;
    const int iso = effectiveIsolation(a.isolation, notes);

    Clock::time_point t0 = Clock::now();
    std::unique_ptr<Far::TopologyRefiner> refiner(createRefiner(s, a.ov.validate));
    if (!refiner) failCreate(a.file);
    const Far::PatchTableFactory::Options po = limitPatchOptions(iso, a.legacySharpCorners);
    refiner->RefineAdaptive(limitAdaptiveOptions(po));
    std::unique_ptr<const Far::PatchTable> table(Far::PatchTableFactory::Create(*refiner, po));
    if (!table) failPatchTable(a.file, "OpenSubdiv could not create the patch table");
    Clock::time_point t1 = Clock::now();

    // One buffer: refined vertices of every level, then the local points.
    const int nRefined = refiner->GetNumVerticesTotal();
    const int nLocal = table->GetNumLocalPoints();
    std::vector<PointD> verts(static_cast<size_t>(nRefined) + static_cast<size_t>(nLocal));
    const int nv0 = refiner->GetLevel(0).GetNumVertices();
    for (int i = 0; i < nv0; ++i)
        for (int k = 0; k < 3; ++k) verts[i].p[k] = m.positions[3 * i + k];
    {
        Far::PrimvarRefinerReal<double> primvar(*refiner);
        PointD* src = verts.data();
        for (int l = 1; l <= refiner->GetMaxLevel(); ++l) {
            PointD* dst = src + refiner->GetLevel(l - 1).GetNumVertices();
            primvar.Interpolate(l, src, dst);
            src = dst;
        }
    }
    if (nLocal > 0) {
        const Far::StencilTableReal<double>* lp = table->GetLocalPointStencilTable<double>();
        if (!lp || lp->GetNumStencils() != nLocal)
            failPatchTable(a.file, "patch table has " + std::to_string(nLocal) +
                                   " local points but no matching double-precision stencil table");
        lp->UpdateValues(verts.data(), verts.data() + nRefined);
    }
    Clock::time_point t2 = Clock::now();

    Far::PtexIndices ptex(*refiner);
    const int numPtex = ptex.GetNumFaces();
    Far::PatchMap patchMap(*table);
    const int N = a.grid;
    const int64_t numSamples = static_cast<int64_t>(numPtex) * (N * N + 4 * a.cornerSamples);
    // Node's readFileSync (osdResult.ts) reads at most 2 GiB.
    const int64_t outBytes = 16 + numSamples * 100;
    if (outBytes > INT32_MAX)
        fail(a.file + ":0: " + std::to_string(numPtex) + " ptex faces x " + std::to_string(N) + "x" +
             std::to_string(N) + " samples would write " + std::to_string(outBytes) +
             " bytes (limit 2 GiB); use a smaller --grid");

    int maxCVs = 0;
    for (int ar = 0; ar < table->GetNumPatchArrays(); ++ar)
        maxCVs = std::max(maxCVs, table->GetNumControlVertices(ar));
    std::vector<double> wP(maxCVs), wDu(maxCVs), wDv(maxCVs);

    std::ofstream out(a.out, std::ios::binary | std::ios::trunc);
    if (!out) fail(a.out + ":0: cannot open output file for writing: " + std::strerror(errno));
    ByteWriter w;
    w.buf.reserve((1 << 20) + 128);
    auto flush = [&]() {
        out.write(reinterpret_cast<const char*>(w.buf.data()), static_cast<std::streamsize>(w.buf.size()));
        w.buf.clear();
    };
    w.putArray("OSDL", 4);
    w.put<int32_t>(2);
    w.put<int32_t>(numPtex);
    w.put<int32_t>(N);
    w.put<int32_t>(a.cornerSamples);

    const double nan = std::numeric_limits<double>::quiet_NaN();
    int64_t found = 0, written = 0;
    int64_t byKind[4] = {0, 0, 0, 0};
    int64_t zeroNormals = 0;
    int maxDepth = -1, facesWithoutSurface = 0, facesPartial = 0;
    auto sample = [&](int face, double u, double v, int& faceFound) {
        const Far::PatchMap::Handle* h = patchMap.FindPatch(face, u, v);
        if (!h) {
            for (int k = 0; k < 12; ++k) w.put<double>(nan);
            w.put<int8_t>(0);
            w.put<int8_t>(-1);
            w.put<int8_t>(KIND_NONE);
            w.put<int8_t>(0);
            ++byKind[KIND_NONE];
        } else {
            const Far::PatchParam param = table->GetPatchParam(*h);
            const Far::PatchDescriptor::Type type =
                table->GetPatchArrayDescriptor(h->arrayIndex).GetType();
            Far::ConstIndexArray cvs = table->GetPatchVertices(*h);
            table->EvaluateBasis(*h, u, v, wP.data(), wDu.data(), wDv.data());
            // EvaluateBasis scales derivatives by 2^depth; a non-quad
            // face's sub-face spans its ptex face at depth 1, so the
            // factor is one power of two too large there.
            const double dScale = param.NonQuadRoot() ? 0.5 : 1.0;
            double P[3] = {0, 0, 0}, du[3] = {0, 0, 0}, dv[3] = {0, 0, 0};
            for (int c = 0; c < cvs.size(); ++c) {
                const PointD& q = verts[cvs[c]];
                for (int k = 0; k < 3; ++k) {
                    P[k] += wP[c] * q.p[k];
                    du[k] += wDu[c] * q.p[k];
                    dv[k] += wDv[c] * q.p[k];
                }
            }
            for (int k = 0; k < 3; ++k) {
                du[k] *= dScale;
                dv[k] *= dScale;
            }
            double n[3] = {du[1] * dv[2] - du[2] * dv[1], du[2] * dv[0] - du[0] * dv[2],
                           du[0] * dv[1] - du[1] * dv[0]};
            const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            const double lu = std::sqrt(du[0] * du[0] + du[1] * du[1] + du[2] * du[2]);
            const double lv = std::sqrt(dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]);
            if (len > 0.0 && len > kNormalSinEps * lu * lv && std::isfinite(len)) {
                for (int k = 0; k < 3; ++k) n[k] /= len;
            } else {
                n[0] = n[1] = n[2] = 0.0;
                ++zeroNormals;
            }
            for (int k = 0; k < 3; ++k) w.put<double>(P[k]);
            for (int k = 0; k < 3; ++k) w.put<double>(du[k]);
            for (int k = 0; k < 3; ++k) w.put<double>(dv[k]);
            for (int k = 0; k < 3; ++k) w.put<double>(n[k]);
            const int depth = param.GetDepth();
            const int kind = sampleKind(type);
            w.put<int8_t>(1);
            w.put<int8_t>(static_cast<int8_t>(depth));
            w.put<int8_t>(static_cast<int8_t>(kind));
            w.put<int8_t>(static_cast<int8_t>(param.GetBoundary()));
            ++found;
            ++faceFound;
            ++byKind[kind];
            maxDepth = std::max(maxDepth, depth);
        }
    };
    for (int face = 0; face < numPtex; ++face) {
        int faceFound = 0;
        for (int j = 0; j < N; ++j) {
            const double v = static_cast<double>(j) / (N - 1);
            for (int i = 0; i < N; ++i, ++written) {
                const double u = static_cast<double>(i) / (N - 1);
                sample(face, u, v, faceFound);
                if (w.buf.size() >= (1u << 20)) {
                    flush();
                    if (!out) break;
                }
            }
        }
        // Toward each corner (0,0), (1,0), (1,1), (0,1): (d, d) from it, d = 2^-1 .. 2^-C.
        for (int corner = 0; corner < 4 && out; ++corner) {
            for (int k = 1; k <= a.cornerSamples; ++k, ++written) {
                const double d = std::ldexp(1.0, -k);
                const double u = (corner == 1 || corner == 2) ? 1.0 - d : d;
                const double v = (corner >= 2) ? 1.0 - d : d;
                int ignored = 0;
                sample(face, u, v, ignored);
            }
        }
        if (w.buf.size() >= (1u << 20)) flush();
        if (faceFound == 0) ++facesWithoutSurface;
        else if (faceFound < N * N) ++facesPartial;
        if (!out) break;
    }
    flush();
    out.close();
    if (!out || written != numSamples) {
        std::remove(a.out.c_str());
        fail(a.out + ":0: error writing output file");
    }
    Clock::time_point t3 = Clock::now();

    if (iso == 0 && found < numSamples)
        notes.push_back("isolation 0: PatchTableFactory makes no patches for non-quad faces");
    std::vector<std::string> warnings = g_osdMessages;
    warnings.insert(warnings.end(), notes.begin(), notes.end());

    std::string j = "{\"file\":" + jsonString(a.file);
    j += ",\"ptexFaces\":" + std::to_string(numPtex);
    j += ",\"N\":" + std::to_string(N);
    j += ",\"samples\":" + std::to_string(numSamples);
    j += ",\"found\":" + std::to_string(found);
    j += ",\"isolation\":" + std::to_string(iso);
    j += ",\"requestedIsolation\":" + std::to_string(a.isolation);
    j += ",\"maxLevel\":" + std::to_string(refiner->GetMaxLevel());
    j += ",\"endCap\":\"gregory-basis\"";
    j += ",\"patchPrecision\":\"double\"";
    j += std::string(",\"legacySharpCorners\":") + (a.legacySharpCorners ? "true" : "false");
    j += ",\"patchesByType\":" + patchesByTypeJson(*table);
    j += ",\"numPatches\":" + std::to_string(table->GetNumPatchesTotal());
    j += ",\"refinedVertices\":" + std::to_string(nRefined);
    j += ",\"localPoints\":" + std::to_string(nLocal);
    j += ",\"samplesByKind\":{\"none\":" + std::to_string(byKind[KIND_NONE]) +
         ",\"regular\":" + std::to_string(byKind[KIND_REGULAR]) +
         ",\"endCap\":" + std::to_string(byKind[KIND_END_CAP]) +
         ",\"other\":" + std::to_string(byKind[KIND_OTHER]) + "}";
    j += ",\"zeroNormals\":" + std::to_string(zeroNormals);
    j += ",\"maxDepth\":" + std::to_string(maxDepth);
    j += ",\"ptexFacesWithoutSurface\":" + std::to_string(facesWithoutSurface);
    j += ",\"ptexFacesPartlyWithoutSurface\":" + std::to_string(facesPartial);
    j += ",\"ms\":{\"patchTable\":" + jsonMs(ms(t0, t1)) + ",\"vertices\":" + jsonMs(ms(t1, t2)) +
         ",\"samples\":" + jsonMs(ms(t2, t3)) + "}";
    j += ",\"sdc\":" + sdcJson(refiner->GetSchemeOptions());
    j += ",\"osdVersion\":" + std::to_string(OPENSUBDIV_VERSION_NUMBER);
    j += ",\"warnings\":" + jsonStringArray(warnings);
    j += ",\"ignoredTags\":" + jsonStringArray(s.ignoredTags);
    j += "}";
    std::printf("%s\n", j.c_str());
    return 0;
}

struct PointD2 {
    double p[2];
    void Clear(void* = nullptr) { p[0] = p[1] = 0.0; }
    void AddWithWeight(const PointD2& src, double w) {
        p[0] += w * src.p[0];
        p[1] += w * src.p[1];
    }
};

// The UV channel of the mesh as a TopologyDescriptor face-varying channel.
// Every face corner must have a texture index (else: error naming the face line).
void attachUVChannel(const std::string& path, const Mesh& m, Setup& s, Far::TopologyDescriptor::FVarChannel& ch) {
    const int nuv = static_cast<int>(m.uvs.size() / 2);
    if (nuv == 0) fail(path + ":0: the file has no texture coordinates (vt)");
    for (int f = 0, ofs = 0; f < m.numFaces(); ++f) {
        for (int j = 0; j < m.faceSizes[f]; ++j, ++ofs) {
            const int t = m.faceUVs[ofs];
            if (t < 0) failAt(path, m.faceLines[f], "face corner without a texture index");
            if (t >= nuv)
                failAt(path, m.faceLines[f], "texture index " + std::to_string(t + 1) + " out of range (" +
                                             std::to_string(nuv) + " vt)");
        }
    }
    ch.numValues = nuv;
    ch.valueIndices = m.faceUVs.data();
    s.desc.numFVarChannels = 1;
    s.desc.fvarChannels = &ch;
}

int modeFVar(const Args& a) {
    Mesh m = parseObj(a.file);
    Setup s;
    buildSetup(a.file, m, a.ov, s);
    Far::TopologyDescriptor::FVarChannel channel;
    attachUVChannel(a.file, m, s, channel);
    std::vector<std::string> notes;
    const int iso = effectiveIsolation(a.isolation, notes);
    const int nuv = channel.numValues;

    ByteWriter w;
    w.buf.reserve(1 << 20);
    w.putArray("OSDF", 4);
    w.put<int32_t>(1);
    w.put<int32_t>(a.level);

    // Uniform refinement of the channel.
    std::unique_ptr<Far::TopologyRefiner> uniform(createRefiner(s, a.ov.validate));
    if (!uniform) failCreate(a.file);
    Far::PtexIndices ptex(*uniform);
    const int numPtex = ptex.GetNumFaces();
    const int N = a.grid;
    w.put<int32_t>(numPtex);
    w.put<int32_t>(N);
    {
        Far::TopologyRefiner::UniformOptions uo(a.level);
        uniform->RefineUniform(uo);
        std::vector<PointD2> src(nuv);
        for (int i = 0; i < nuv; ++i) src[i] = PointD2{{m.uvs[2 * i], m.uvs[2 * i + 1]}};
        Far::PrimvarRefinerReal<double> primvar(*uniform);
        for (int l = 1; l <= a.level; ++l) {
            const Far::TopologyLevel& L = uniform->GetLevel(l);
            std::vector<PointD2> dst(L.GetNumFVarValues(0));
            const PointD2* sp = src.data();
            PointD2* dp = dst.data();
            primvar.InterpolateFaceVarying(l, sp, dp, 0);
            w.put<int32_t>(l);
            w.put<int32_t>(L.GetNumFaceVertices());
            for (int f = 0; f < L.GetNumFaces(); ++f) {
                Far::ConstIndexArray fv = L.GetFaceFVarValues(f, 0);
                for (int j = 0; j < fv.size(); ++j) {
                    w.put<double>(dst[fv[j]].p[0]);
                    w.put<double>(dst[fv[j]].p[1]);
                }
            }
            src.swap(dst);
        }
    }

    // Face-varying patches.
    std::unique_ptr<Far::TopologyRefiner> refiner(createRefiner(s, a.ov.validate));
    if (!refiner) failCreate(a.file);
    Far::PatchTableFactory::Options po = limitPatchOptions(iso, false);
    po.generateFVarTables = true;
    po.generateFVarLegacyLinearPatches = false;
    po.SetFVarPatchPrecision<double>();
    Far::TopologyRefiner::AdaptiveOptions ao = limitAdaptiveOptions(po);
    ao.considerFVarChannels = true;
    refiner->RefineAdaptive(ao);
    std::unique_ptr<const Far::PatchTable> table(Far::PatchTableFactory::Create(*refiner, po));
    if (!table) failPatchTable(a.file, "OpenSubdiv could not create the patch table");
    if (table->GetNumFVarChannels() != 1) failPatchTable(a.file, "patch table has no face-varying channel");

    const int nRefined = refiner->GetNumFVarValuesTotal(0);
    const int nLocal = table->GetNumLocalPointsFaceVarying(0);
    std::vector<PointD2> values(static_cast<size_t>(nRefined) + static_cast<size_t>(nLocal));
    for (int i = 0; i < nuv; ++i) values[i] = PointD2{{m.uvs[2 * i], m.uvs[2 * i + 1]}};
    {
        Far::PrimvarRefinerReal<double> primvar(*refiner);
        PointD2* src = values.data();
        for (int l = 1; l <= refiner->GetMaxLevel(); ++l) {
            PointD2* dst = src + refiner->GetLevel(l - 1).GetNumFVarValues(0);
            primvar.InterpolateFaceVarying(l, src, dst, 0);
            src = dst;
        }
    }
    if (nLocal > 0) {
        const Far::StencilTableReal<double>* lp = table->GetLocalPointFaceVaryingStencilTable<double>(0);
        if (!lp || lp->GetNumStencils() != nLocal)
            failPatchTable(a.file, "patch table has " + std::to_string(nLocal) +
                                   " face-varying local points but no matching double-precision stencil table");
        lp->UpdateValues(values.data(), values.data() + nRefined);
    }
    const bool linear = table->GetFVarPatchDescriptor(0).GetType() == Far::PatchDescriptor::QUADS;
    Far::PatchMap patchMap(*table);
    const int64_t numSamples = static_cast<int64_t>(numPtex) * (N * N + 4 * a.cornerSamples);
    if (static_cast<int64_t>(w.buf.size()) + numSamples * 17 > INT32_MAX)
        fail(a.file + ":0: output would exceed 2 GiB; use a smaller --grid or --level");
    std::vector<double> wP(64), wDu(64), wDv(64);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    int64_t byKind[4] = {0, 0, 0, 0};
    for (int face = 0; face < numPtex; ++face) {
        for (int j = 0; j < N; ++j) {
            const double v = static_cast<double>(j) / (N - 1);
            for (int i = 0; i < N; ++i) {
                const double u = static_cast<double>(i) / (N - 1);
                const Far::PatchMap::Handle* h = patchMap.FindPatch(face, u, v);
                if (!h) {
                    w.put<double>(nan);
                    w.put<double>(nan);
                    w.put<int8_t>(0);
                    ++byKind[0];
                    continue;
                }
                Far::ConstIndexArray cvs = table->GetPatchFVarValues(*h, 0);
                if (cvs.size() > 64) failPatchTable(a.file, "face-varying patch with more than 64 points");
                table->EvaluateBasisFaceVarying(*h, u, v, wP.data(), wDu.data(), wDv.data(), 0, 0, 0, 0);
                double uv[2] = {0, 0};
                for (int c = 0; c < cvs.size(); ++c) {
                    uv[0] += wP[c] * values[cvs[c]].p[0];
                    uv[1] += wP[c] * values[cvs[c]].p[1];
                }
                const int kind = linear ? 3 : table->GetPatchFVarPatchParam(*h, 0).IsRegular() ? 1 : 2;
                w.put<double>(uv[0]);
                w.put<double>(uv[1]);
                w.put<int8_t>(static_cast<int8_t>(kind));
                ++byKind[kind];
            }
        }
    }
    {
        std::ofstream out(a.out, std::ios::binary | std::ios::trunc);
        if (!out) fail(a.out + ":0: cannot open output file for writing: " + std::strerror(errno));
        out.write(reinterpret_cast<const char*>(w.buf.data()), static_cast<std::streamsize>(w.buf.size()));
        out.close();
        if (!out) {
            std::remove(a.out.c_str());
            fail(a.out + ":0: error writing output file");
        }
    }
    std::vector<std::string> warnings = g_osdMessages;
    warnings.insert(warnings.end(), notes.begin(), notes.end());
    std::string j = "{\"file\":" + jsonString(a.file);
    j += ",\"levels\":" + std::to_string(a.level);
    j += ",\"uvs\":" + std::to_string(nuv);
    j += ",\"ptexFaces\":" + std::to_string(numPtex);
    j += ",\"N\":" + std::to_string(N);
    j += ",\"isolation\":" + std::to_string(iso);
    j += ",\"fvarPatch\":" + jsonString(linear ? "linear" : "bspline");
    j += ",\"samplesByKind\":{\"none\":" + std::to_string(byKind[0]) + ",\"regular\":" +
         std::to_string(byKind[1]) + ",\"irregular\":" + std::to_string(byKind[2]) + ",\"linear\":" +
         std::to_string(byKind[3]) + "}";
    j += ",\"sdc\":" + sdcJson(refiner->GetSchemeOptions());
    j += ",\"osdVersion\":" + std::to_string(OPENSUBDIV_VERSION_NUMBER);
    j += ",\"warnings\":" + jsonStringArray(warnings);
    j += ",\"ignoredTags\":" + jsonStringArray(s.ignoredTags);
    j += "}";
    std::printf("%s\n", j.c_str());
    return 0;
}

int modePlanTime(const Args& a) {
    typedef std::chrono::steady_clock Clock;
    auto ms = [](Clock::time_point t0, Clock::time_point t1) {
        return std::chrono::duration<double, std::milli>(t1 - t0).count();
    };
    Mesh m = parseObj(a.file);
    Setup s;
    buildSetup(a.file, m, a.ov, s);
    std::vector<std::string> notes;
    const int iso = effectiveIsolation(a.isolation, notes);
    const Far::PatchTableFactory::Options po = limitPatchOptions(iso, a.legacySharpCorners);
    const Far::TopologyRefiner::AdaptiveOptions ao = limitAdaptiveOptions(po);
    typedef Far::StencilTableFactoryReal<double> StencilFactory;

    std::vector<double> tCreate, tRefine, tPatch, tStencil, tTotal, tMap;
    size_t patchBytes = 0, stencilBytes = 0;
    int numPatches = 0, numStencils = 0, numLocal = 0, maxLevel = 0, refinedVerts = 0;
    size_t numWeights = 0;
    std::string byType = "{}";
    std::vector<std::string> firstMessages;
    for (int rep = 0; rep < a.reps + 1; ++rep) {
        Clock::time_point t0 = Clock::now();
        Far::TopologyRefiner* r = createRefiner(s, a.ov.validate);
        Clock::time_point t1 = Clock::now();
        if (!r) failCreate(a.file);
        std::unique_ptr<Far::TopologyRefiner> refiner(r);
        refiner->RefineAdaptive(ao);
        Clock::time_point t2 = Clock::now();
        std::unique_ptr<const Far::PatchTable> table(Far::PatchTableFactory::Create(*refiner, po));
        Clock::time_point t3 = Clock::now();
        if (!table) failPatchTable(a.file, "OpenSubdiv could not create the patch table");

        // Patches index vertices of every level, so the stencils must cover
        // the intermediate levels too (as Osd::Mesh does for adaptive meshes);
        // with generateIntermediateLevels false AppendLocalPointStencilTable
        // rejects the base table (see the comment at the top).
        StencilFactory::Options so;
        so.interpolationMode = StencilFactory::INTERPOLATE_VERTEX;
        so.generateIntermediateLevels = true;
        so.generateOffsets = true;
        so.generateControlVerts = false;
        so.maxLevel = static_cast<unsigned int>(refiner->GetMaxLevel());
        std::unique_ptr<const Far::StencilTableReal<double>> base(StencilFactory::Create(*refiner, so));
        if (!base) failPatchTable(a.file, "OpenSubdiv could not create the stencil table");
        std::unique_ptr<const Far::StencilTableReal<double>> full;
        const Far::StencilTableReal<double>* lp = table->GetLocalPointStencilTable<double>();
        if (lp && lp->GetNumStencils() > 0) {
            full.reset(StencilFactory::AppendLocalPointStencilTable(*refiner, base.get(), lp));
            if (!full) failPatchTable(a.file, "AppendLocalPointStencilTable failed");
        }
        Clock::time_point t4 = Clock::now();
        { Far::PatchMap map(*table); }
        Clock::time_point t5 = Clock::now();
        const Far::StencilTableReal<double>* st = full ? full.get() : base.get();

        patchBytes = patchTableBytes(*table);
        stencilBytes = stencilTableBytes(st);
        numPatches = table->GetNumPatchesTotal();
        numStencils = st->GetNumStencils();
        numWeights = st->GetWeights().size();
        numLocal = table->GetNumLocalPoints();
        maxLevel = refiner->GetMaxLevel();
        refinedVerts = refiner->GetNumVerticesTotal();
        if (rep == 0) {
            byType = patchesByTypeJson(*table);
            firstMessages = g_osdMessages;
            g_captureMessages = false;
            continue;
        }
        tCreate.push_back(ms(t0, t1));
        tRefine.push_back(ms(t1, t2));
        tPatch.push_back(ms(t2, t3));
        tStencil.push_back(ms(t3, t4));
        tMap.push_back(ms(t4, t5));
        tTotal.push_back(ms(t0, t4));
    }
    firstMessages.insert(firstMessages.end(), notes.begin(), notes.end());

    std::string j = "{\"file\":" + jsonString(a.file);
    j += ",\"isolation\":" + std::to_string(iso);
    j += ",\"createMs\":" + jsonMs(median(tCreate));
    j += ",\"refineMs\":" + jsonMs(median(tRefine));
    j += ",\"patchTableMs\":" + jsonMs(median(tPatch));
    j += ",\"stencilTableMs\":" + jsonMs(median(tStencil));
    j += ",\"totalMs\":" + jsonMs(median(tTotal));
    j += ",\"minTotalMs\":" + jsonMs(*std::min_element(tTotal.begin(), tTotal.end()));
    j += ",\"patchMapMs\":" + jsonMs(median(tMap));
    j += ",\"patchTableBytes\":" + std::to_string(patchBytes);
    j += ",\"stencilTableBytes\":" + std::to_string(stencilBytes);
    j += ",\"numPatches\":" + std::to_string(numPatches);
    j += ",\"numStencils\":" + std::to_string(numStencils);
    j += ",\"numStencilWeights\":" + std::to_string(numWeights);
    j += ",\"localPoints\":" + std::to_string(numLocal);
    j += ",\"refinedVertices\":" + std::to_string(refinedVerts);
    j += ",\"maxLevel\":" + std::to_string(maxLevel);
    j += ",\"patchesByType\":" + byType;
    j += ",\"reps\":" + std::to_string(a.reps);
    j += ",\"warmup\":1,\"precision\":\"double\",\"endCap\":\"gregory-basis\"";
    j += std::string(",\"legacySharpCorners\":") + (a.legacySharpCorners ? "true" : "false");
    j += ",\"osdVersion\":" + std::to_string(OPENSUBDIV_VERSION_NUMBER);
    j += ",\"warnings\":" + jsonStringArray(firstMessages);
    j += "}";
    std::printf("%s\n", j.c_str());
    return 0;
}

//------------------------------------------------------------------------------
// Command line
//------------------------------------------------------------------------------

int parseIntArg(const std::string& flag, const std::string& v, int lo, int hi) {
    long x;
    if (!parseLong(v, x) || x < lo || x > hi)
        fail(flag + " expects an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
             " (got '" + v + "')", true);
    return static_cast<int>(x);
}

Args parseArgs(int argc, char** argv) {
    Args a;
    if (argc < 2) fail("missing mode", true);
    a.mode = argv[1];
    if (a.mode == "-h" || a.mode == "--help") {
        std::fputs(kUsage, stdout);
        std::exit(0);
    }
    if (a.mode != "refine" && a.mode != "time" && a.mode != "info" && a.mode != "limit" &&
        a.mode != "plantime" && a.mode != "fvar")
        fail("unknown mode '" + a.mode + "'", true);
    const bool adaptiveMode = a.mode == "limit" || a.mode == "plantime" || a.mode == "fvar";

    for (int i = 2; i < argc; ++i) {
        std::string arg = argv[i];
        std::string val;
        bool hasInline = false;
        if (arg.size() > 2 && arg.compare(0, 2, "--") == 0) {
            size_t eq = arg.find('=');
            if (eq != std::string::npos) {
                val = arg.substr(eq + 1);
                arg = arg.substr(0, eq);
                hasInline = true;
            }
        }
        auto value = [&]() -> std::string {
            if (hasInline) return val;
            if (i + 1 >= argc) fail(arg + " needs a value", true);
            return argv[++i];
        };
        if (arg == "-h" || arg == "--help") {
            std::fputs(kUsage, stdout);
            std::exit(0);
        } else if (arg == "--level" && (a.mode == "refine" || a.mode == "time" || a.mode == "fvar")) {
            a.level = parseIntArg(arg, value(), 1, 15);
        } else if ((arg == "-o" || arg == "--out") && (a.mode == "refine" || a.mode == "limit" || a.mode == "fvar")) {
            a.out = value();
            if (a.out.empty()) fail("-o needs a non-empty path", true);
        } else if (arg == "--grid" && (a.mode == "limit" || a.mode == "fvar")) {
            a.grid = parseIntArg(arg, value(), 2, 1024);
        } else if (arg == "--corner-samples" && a.mode == "limit") {
            a.cornerSamples = parseIntArg(arg, value(), 0, 30);
        } else if (arg == "--isolation" && adaptiveMode) {
            a.isolation = parseIntArg(arg, value(), 0, 15);
        } else if (arg == "--legacy-sharp-corners" && adaptiveMode && !hasInline) {
            a.legacySharpCorners = true;
        } else if (arg == "--reps" && (a.mode == "time" || a.mode == "plantime")) {
            a.reps = parseIntArg(arg, value(), 1, 100000);
            a.hasReps = true;
        } else if (arg == "--boundary") {
            std::string v = value();
            a.ov.hasBoundary = true;
            if (v == "none") a.ov.boundary = Sdc::Options::VTX_BOUNDARY_NONE;
            else if (v == "edge" || v == "edge-only") a.ov.boundary = Sdc::Options::VTX_BOUNDARY_EDGE_ONLY;
            else if (v == "edge-and-corner") a.ov.boundary = Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER;
            else fail("--boundary expects none|edge|edge-and-corner (got '" + v + "')", true);
        } else if (arg == "--creasing") {
            std::string v = value();
            a.ov.hasCreasing = true;
            if (v == "uniform" || v == "normal") a.ov.creasing = Sdc::Options::CREASE_UNIFORM;
            else if (v == "chaikin") a.ov.creasing = Sdc::Options::CREASE_CHAIKIN;
            else fail("--creasing expects uniform|chaikin (got '" + v + "')", true);
        } else if (arg == "--triangles") {
            std::string v = value();
            a.ov.hasTriangles = true;
            if (v == "catmark") a.ov.triangles = Sdc::Options::TRI_SUB_CATMARK;
            else if (v == "smooth") a.ov.triangles = Sdc::Options::TRI_SUB_SMOOTH;
            else fail("--triangles expects catmark|smooth (got '" + v + "')", true);
        } else if (arg == "--fvar" && a.mode == "fvar") {
            a.ov.fvar = parseIntArg(arg, value(), 0, 5);
        } else if (arg == "--validate" && !hasInline) {
            a.ov.validate = true;
        } else if (!arg.empty() && arg[0] == '-' && arg != "-") {
            fail("unknown option '" + std::string(argv[i]) + "' for mode " + a.mode, true);
        } else {
            if (!a.file.empty()) fail("more than one input file ('" + a.file + "', '" + arg + "')", true);
            a.file = arg;
        }
    }
    if (a.file.empty()) fail("missing input FILE.obj", true);
    if ((a.mode == "refine" || a.mode == "time" || a.mode == "fvar") && a.level < 0)
        fail("--level N is required for mode " + a.mode, true);
    if ((a.mode == "limit" || a.mode == "fvar") && a.grid < 0) fail("--grid N is required for mode " + a.mode, true);
    if ((a.mode == "refine" || a.mode == "limit" || a.mode == "fvar") && a.out.empty())
        fail("-o OUT.bin is required for mode " + a.mode, true);
    return a;
}

}  // namespace

int main(int argc, char** argv) {
    Far::SetErrorCallback(onOsdError);
    Far::SetWarningCallback(onOsdWarning);
    try {
        if (!hostIsLittleEndian()) fail("this harness writes little-endian data and needs a little-endian host");
        Args a = parseArgs(argc, argv);
        if (a.mode == "refine") return modeRefine(a);
        if (a.mode == "time") return modeTime(a);
        if (a.mode == "limit") return modeLimit(a);
        if (a.mode == "plantime") return modePlanTime(a);
        if (a.mode == "fvar") return modeFVar(a);
        return modeInfo(a);
    } catch (const HarnessError& e) {
        std::fprintf(stderr, "osd_harness: %s\n", e.message.c_str());
        if (e.showUsage) std::fputs(kUsage, stderr);
        return 2;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "osd_harness: out of memory\n");
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "osd_harness: error: %s\n", e.what());
        return 2;
    } catch (...) {
        std::fprintf(stderr, "osd_harness: unknown error\n");
        return 2;
    }
}
