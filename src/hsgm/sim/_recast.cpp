// hsgm.sim._recast: a single-tile Recast/Detour navmesh for Python (pybind11).
//
// Everything here is in Recast's frame: y up, metres (habitat's world frame).
// hsgm.sim.navmesh converts to and from hsgm's internal z-up frame.
// Queries are serialised by a mutex and run with the GIL released.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <DetourCommon.h>
#include <DetourNavMesh.h>
#include <DetourNavMeshBuilder.h>
#include <DetourNavMeshQuery.h>
#include <Recast.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using IntArray = py::array_t<int32_t, py::array::c_style | py::array::forcecast>;
using ByteArray = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>;

constexpr int kMaxQueryNodes = 65535;
constexpr int kMaxVisited = 256;
constexpr unsigned short kWalkFlag = 1;

struct NoSurfaceError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct BuildSettings {
    float cell_size, cell_height, agent_height, agent_radius, max_climb, max_slope_deg;
    float region_min_size, region_merge_size, edge_max_len, edge_max_error;
    int verts_per_poly;
    float detail_sample_dist, detail_sample_max_error;
    bool filter_low_hanging, filter_ledge, filter_low_height;
};

// Owners for Recast's intermediate structures.
struct RecastBuffers {
    rcHeightfield* solid = rcAllocHeightfield();
    rcCompactHeightfield* chf = rcAllocCompactHeightfield();
    rcContourSet* cset = rcAllocContourSet();
    rcPolyMesh* pmesh = rcAllocPolyMesh();
    rcPolyMeshDetail* dmesh = rcAllocPolyMeshDetail();
    ~RecastBuffers() {
        rcFreeHeightField(solid);
        rcFreeCompactHeightfield(chf);
        rcFreeContourSet(cset);
        rcFreePolyMesh(pmesh);
        rcFreePolyMeshDetail(dmesh);
    }
};

void check(bool ok, const char* stage) {
    if (!ok)
        throw std::runtime_error(std::string("Recast failed at ") + stage +
                                 " (out of memory, or the scene is too large for one tile: try a larger cell_size)");
}

rcConfig make_config(const BuildSettings& s, const float* verts, int nv) {
    rcConfig cfg;
    std::memset(&cfg, 0, sizeof(cfg));
    cfg.cs = s.cell_size;
    cfg.ch = s.cell_height;
    cfg.walkableSlopeAngle = s.max_slope_deg;
    cfg.walkableHeight = static_cast<int>(std::ceil(s.agent_height / cfg.ch));
    cfg.walkableClimb = static_cast<int>(std::floor(s.max_climb / cfg.ch));
    cfg.walkableRadius = static_cast<int>(std::ceil(s.agent_radius / cfg.cs));
    cfg.maxEdgeLen = static_cast<int>(s.edge_max_len / s.cell_size);
    cfg.maxSimplificationError = s.edge_max_error;
    cfg.minRegionArea = static_cast<int>(s.region_min_size * s.region_min_size);
    cfg.mergeRegionArea = static_cast<int>(s.region_merge_size * s.region_merge_size);
    cfg.maxVertsPerPoly = s.verts_per_poly;
    cfg.detailSampleDist = s.detail_sample_dist < 0.9f ? 0.0f : s.cell_size * s.detail_sample_dist;
    cfg.detailSampleMaxError = s.cell_height * s.detail_sample_max_error;
    rcCalcBounds(verts, nv, cfg.bmin, cfg.bmax);
    // Put cell centres (not borders) on the bounds' grid so surfaces aligned to it are not
    // rounded outwards on one side only; the one-cell margin keeps the mesh inside the grid.
    cfg.bmin[0] -= 0.5f * cfg.cs;
    cfg.bmin[2] -= 0.5f * cfg.cs;
    cfg.bmax[0] += 0.5f * cfg.cs;
    cfg.bmax[2] += 0.5f * cfg.cs;
    rcCalcGridSize(cfg.bmin, cfg.bmax, cfg.cs, &cfg.width, &cfg.height);
    return cfg;
}

// Lower the heightfield's origin so a surface at height `origin` falls on a cell boundary.
void align_heights(rcConfig& cfg, float origin) {
    if (!std::isfinite(origin)) return;
    const float k = std::ceil((origin - cfg.bmin[1]) / cfg.ch);
    cfg.bmin[1] = origin - k * cfg.ch + 1e-3f * cfg.ch;
}

void rasterize(rcContext& ctx, const rcConfig& cfg, const BuildSettings& s, RecastBuffers& b,
               const float* verts, int nv, const int* tris, int nt, const unsigned char* walkable) {
    check(rcCreateHeightfield(&ctx, *b.solid, cfg.width, cfg.height, cfg.bmin, cfg.bmax, cfg.cs, cfg.ch),
          "rcCreateHeightfield");
    std::vector<unsigned char> areas(static_cast<size_t>(nt), 0);
    rcMarkWalkableTriangles(&ctx, cfg.walkableSlopeAngle, verts, nv, tris, nt, areas.data());
    if (walkable)
        for (int i = 0; i < nt; ++i)
            if (!walkable[i]) areas[i] = RC_NULL_AREA;
    check(rcRasterizeTriangles(&ctx, verts, nv, tris, areas.data(), nt, *b.solid, cfg.walkableClimb),
          "rcRasterizeTriangles");
    if (s.filter_low_hanging) rcFilterLowHangingWalkableObstacles(&ctx, cfg.walkableClimb, *b.solid);
    if (s.filter_ledge) rcFilterLedgeSpans(&ctx, cfg.walkableHeight, cfg.walkableClimb, *b.solid);
    if (s.filter_low_height) rcFilterWalkableLowHeightSpans(&ctx, cfg.walkableHeight, *b.solid);
}

void build_polygons(rcContext& ctx, const rcConfig& cfg, RecastBuffers& b) {
    check(rcBuildCompactHeightfield(&ctx, cfg.walkableHeight, cfg.walkableClimb, *b.solid, *b.chf),
          "rcBuildCompactHeightfield");
    check(rcErodeWalkableArea(&ctx, cfg.walkableRadius, *b.chf), "rcErodeWalkableArea");
    check(rcBuildDistanceField(&ctx, *b.chf), "rcBuildDistanceField");
    check(rcBuildRegions(&ctx, *b.chf, 0, cfg.minRegionArea, cfg.mergeRegionArea), "rcBuildRegions");
    check(rcBuildContours(&ctx, *b.chf, cfg.maxSimplificationError, cfg.maxEdgeLen, *b.cset),
          "rcBuildContours");
    check(rcBuildPolyMesh(&ctx, *b.cset, cfg.maxVertsPerPoly, *b.pmesh), "rcBuildPolyMesh");
    if (b.pmesh->npolys == 0) throw NoSurfaceError("no walkable polygons");
    check(rcBuildPolyMeshDetail(&ctx, *b.pmesh, *b.chf, cfg.detailSampleDist, cfg.detailSampleMaxError,
                                *b.dmesh),
          "rcBuildPolyMeshDetail");
}

// Tile data (dtAlloc'ed, owned by the caller) from the poly and detail meshes.
std::vector<unsigned char> create_tile(const rcConfig& cfg, const BuildSettings& s, RecastBuffers& b) {
    rcPolyMesh& pm = *b.pmesh;
    for (int i = 0; i < pm.npolys; ++i) pm.flags[i] = pm.areas[i] == RC_WALKABLE_AREA ? kWalkFlag : 0;
    dtNavMeshCreateParams p;
    std::memset(&p, 0, sizeof(p));
    p.verts = pm.verts;
    p.vertCount = pm.nverts;
    p.polys = pm.polys;
    p.polyAreas = pm.areas;
    p.polyFlags = pm.flags;
    p.polyCount = pm.npolys;
    p.nvp = pm.nvp;
    p.detailMeshes = b.dmesh->meshes;
    p.detailVerts = b.dmesh->verts;
    p.detailVertsCount = b.dmesh->nverts;
    p.detailTris = b.dmesh->tris;
    p.detailTriCount = b.dmesh->ntris;
    p.walkableHeight = s.agent_height;
    p.walkableRadius = s.agent_radius;
    p.walkableClimb = s.max_climb;
    rcVcopy(p.bmin, pm.bmin);
    rcVcopy(p.bmax, pm.bmax);
    p.cs = cfg.cs;
    p.ch = cfg.ch;
    p.buildBvTree = true;
    unsigned char* data = nullptr;
    int size = 0;
    if (!dtCreateNavMeshData(&p, &data, &size))
        throw std::runtime_error("dtCreateNavMeshData failed (too many vertices for one tile?)");
    std::vector<unsigned char> out(data, data + size);
    dtFree(data);
    return out;
}

// The byte size a tile with this header must have (mirrors dtCreateNavMeshData's layout).
int expected_tile_size(const dtMeshHeader& h) {
    return dtAlign4(sizeof(dtMeshHeader)) + dtAlign4(sizeof(float) * 3 * h.vertCount) +
           dtAlign4(sizeof(dtPoly) * h.polyCount) + dtAlign4(sizeof(dtLink) * h.maxLinkCount) +
           dtAlign4(sizeof(dtPolyDetail) * h.detailMeshCount) +
           dtAlign4(sizeof(float) * 3 * h.detailVertCount) + dtAlign4(4 * h.detailTriCount) +
           dtAlign4(sizeof(dtBVNode) * h.bvNodeCount) +
           dtAlign4(sizeof(dtOffMeshConnection) * h.offMeshConCount);
}

void validate_tile(const std::string& data) {
    if (data.size() < sizeof(dtMeshHeader)) throw std::invalid_argument("tile data too short");
    dtMeshHeader h;
    std::memcpy(&h, data.data(), sizeof(h));
    if (h.magic != DT_NAVMESH_MAGIC) throw std::invalid_argument("not Detour tile data (bad magic)");
    if (h.version != DT_NAVMESH_VERSION) throw std::invalid_argument("unsupported Detour tile version");
    if (h.polyCount <= 0 || h.vertCount < 0 || h.maxLinkCount < 0 || h.detailMeshCount != h.polyCount ||
        h.detailVertCount < 0 || h.detailTriCount < 0 || h.bvNodeCount < 0 || h.offMeshConCount < 0)
        throw std::invalid_argument("tile header has invalid counts");
    if (static_cast<size_t>(expected_tile_size(h)) != data.size())
        throw std::invalid_argument("tile data size does not match its header (truncated?)");
}

// A tiny seeded generator for dtNavMeshQuery::findRandomPoint (which takes a plain function).
thread_local uint64_t g_rand_state = 0x9E3779B97F4A7C15ull;

float next_random() {
    uint64_t z = (g_rand_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<float>(z >> 40) * (1.0f / 16777216.0f);  // [0, 1)
}

void read_point(const FloatArray& a, float out[3], const char* name) {
    if (a.size() != 3) throw std::invalid_argument(std::string(name) + " must have 3 coordinates");
    const float* p = a.data();
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(p[i])) throw std::invalid_argument(std::string(name) + " is not finite");
        out[i] = p[i];
    }
}

py::array_t<float> to_array(const float* p, py::ssize_t n_points) {
    py::array_t<float> out({n_points, static_cast<py::ssize_t>(3)});
    if (n_points) std::memcpy(out.mutable_data(), p, sizeof(float) * 3 * static_cast<size_t>(n_points));
    return out;
}

py::array_t<float> to_vec3(const float* p) {
    py::array_t<float> out(3);
    std::memcpy(out.mutable_data(), p, sizeof(float) * 3);
    return out;
}

class NavMeshCore {
public:
    explicit NavMeshCore(std::vector<unsigned char> tile) : tile_(std::move(tile)) {
        nav_ = dtAllocNavMesh();
        query_ = dtAllocNavMeshQuery();
        if (!nav_ || !query_) throw std::runtime_error("out of memory allocating the navmesh");
        // The navmesh gets its own copy so tile_ stays the pristine serialisable bytes.
        auto* data = static_cast<unsigned char*>(dtAlloc(tile_.size(), DT_ALLOC_PERM));
        std::memcpy(data, tile_.data(), tile_.size());
        if (dtStatusFailed(nav_->init(data, static_cast<int>(tile_.size()), DT_TILE_FREE_DATA))) {
            dtFree(data);
            throw std::invalid_argument("Detour rejected the tile data");
        }
        if (dtStatusFailed(query_->init(nav_, kMaxQueryNodes)))
            throw std::runtime_error("dtNavMeshQuery init failed");
        filter_.setIncludeFlags(kWalkFlag);
        filter_.setExcludeFlags(0);
        tile_ptr_ = static_cast<const dtNavMesh*>(nav_)->getTile(0);
        const int n = tile_ptr_->header->polyCount;
        path_.resize(static_cast<size_t>(n) + 1);
        straight_.resize((static_cast<size_t>(n) * 2 + 4) * 3);
        label_islands();
    }
    ~NavMeshCore() {
        dtFreeNavMeshQuery(query_);
        dtFreeNavMesh(nav_);
    }
    NavMeshCore(const NavMeshCore&) = delete;
    NavMeshCore& operator=(const NavMeshCore&) = delete;

    py::bytes data() const {
        return py::bytes(reinterpret_cast<const char*>(tile_.data()), tile_.size());
    }
    int poly_count() const { return tile_ptr_->header->polyCount; }
    int island_count() const { return n_islands_; }
    py::array_t<float> bounds() const {
        float b[6];
        rcVcopy(b, tile_ptr_->header->bmin);
        rcVcopy(b + 3, tile_ptr_->header->bmax);
        return to_array(b, 2);
    }

    // (poly ref or 0, nearest point on the navmesh) within half extents of p.
    py::tuple nearest(const FloatArray& p, const FloatArray& ext) {
        float c[3], e[3], out[3] = {0, 0, 0};
        read_point(p, c, "point");
        read_point(ext, e, "extents");
        dtPolyRef ref = 0;
        {
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(mutex_);
            query_->findNearestPoly(c, e, &filter_, &ref, out);
        }
        return py::make_tuple(static_cast<int64_t>(ref), to_vec3(out));
    }

    // Like habitat's isNavigable: a poly lies under p in xz and within max_dy vertically.
    bool is_navigable(const FloatArray& p, float max_dy) {
        float c[3], out[3];
        read_point(p, c, "point");
        const float ext[3] = {0.0f, max_dy, 0.0f};
        dtPolyRef ref = 0;
        py::gil_scoped_release release;
        std::lock_guard<std::mutex> lock(mutex_);
        query_->findNearestPoly(c, ext, &filter_, &ref, out);
        if (!ref) return false;
        const float dx = out[0] - c[0], dz = out[2] - c[2];
        return std::fabs(out[1] - c[1]) <= max_dy && dx * dx + dz * dz <= 1e-8f;
    }

    // Straight-path corners from a to b (both snapped); empty when no complete path exists.
    py::array_t<float> path(const FloatArray& a, const FloatArray& b, const FloatArray& ext) {
        float pa[3], pb[3], e[3];
        read_point(a, pa, "a");
        read_point(b, pb, "b");
        read_point(ext, e, "extents");
        int n = 0;
        {
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(mutex_);
            n = straight_path(pa, pb, e);
        }
        return to_array(straight_.data(), n);
    }

    // Sum of the straight path's segment lengths (m); inf when no complete path exists.
    double geodesic(const FloatArray& a, const FloatArray& b, const FloatArray& ext) {
        float pa[3], pb[3], e[3];
        read_point(a, pa, "a");
        read_point(b, pb, "b");
        read_point(ext, e, "extents");
        py::gil_scoped_release release;
        std::lock_guard<std::mutex> lock(mutex_);
        const int n = straight_path(pa, pb, e);
        if (n == 0) return std::numeric_limits<double>::infinity();
        double total = 0.0;
        for (int i = 1; i < n; ++i) total += dtVdist(&straight_[3 * (i - 1)], &straight_[3 * i]);
        return total;
    }

    // Like habitat's tryStep: slide along the surface, end height from the poly; (end, collided).
    py::tuple try_step(const FloatArray& a, const FloatArray& b, const FloatArray& ext, float eps) {
        float pa[3], pb[3], e[3], start[3], end[3];
        read_point(a, pa, "a");
        read_point(b, pb, "b");
        read_point(ext, e, "extents");
        bool ok = false;
        {
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(mutex_);
            dtPolyRef ref = 0;
            query_->findNearestPoly(pa, e, &filter_, &ref, start);
            if (ref) {
                dtVcopy(end, start);
                dtPolyRef visited[kMaxVisited];
                int n_visited = 0;
                query_->moveAlongSurface(ref, start, pb, &filter_, end, visited, &n_visited, kMaxVisited);
                float h = end[1];
                if (n_visited > 0 && dtStatusSucceed(query_->getPolyHeight(visited[n_visited - 1], end, &h)))
                    end[1] = h;
                ok = true;
            }
        }
        if (!ok) return py::make_tuple(to_vec3(pa), true);
        const float dx = end[0] - pb[0], dz = end[2] - pb[2];
        const bool collided = dx * dx + dz * dz > eps * eps;
        return py::make_tuple(to_vec3(end), collided);
    }

    // n area-weighted random points on the navmesh from a seeded generator.
    py::array_t<float> random_points(uint64_t seed, int n) {
        if (n < 0) throw std::invalid_argument("n must be >= 0");
        std::vector<float> pts(static_cast<size_t>(n) * 3);
        {
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(mutex_);
            g_rand_state = seed;
            for (int i = 0; i < n; ++i) {
                dtPolyRef ref = 0;
                if (dtStatusFailed(query_->findRandomPoint(&filter_, next_random, &ref, &pts[3 * i])))
                    throw std::runtime_error("findRandomPoint failed");
            }
        }
        return to_array(pts.data(), n);
    }

    // Connected-component id of the poly a ref names (-1 for 0 / invalid refs).
    int island_of_ref(int64_t ref) const {
        if (ref <= 0 || !nav_->isValidPolyRef(static_cast<dtPolyRef>(ref))) return -1;
        return islands_[nav_->decodePolyIdPoly(static_cast<dtPolyRef>(ref))];
    }

    py::array_t<int32_t> poly_islands() const {
        py::array_t<int32_t> out(static_cast<py::ssize_t>(islands_.size()));
        std::memcpy(out.mutable_data(), islands_.data(), sizeof(int32_t) * islands_.size());
        return out;
    }

    // Detail-mesh triangles: (T*3, 3) vertices (one triple per triangle) and (T,) poly index.
    py::tuple detail_triangles() const {
        const dtMeshTile* t = tile_ptr_;
        std::vector<float> verts;
        std::vector<int32_t> poly_of;
        verts.reserve(static_cast<size_t>(t->header->detailTriCount) * 9);
        for (int i = 0; i < t->header->polyCount; ++i) {
            const dtPoly& poly = t->polys[i];
            if (poly.getType() == DT_POLYTYPE_OFFMESH_CONNECTION) continue;
            const dtPolyDetail& pd = t->detailMeshes[i];
            for (int j = 0; j < pd.triCount; ++j) {
                const unsigned char* tri = &t->detailTris[(pd.triBase + j) * 4];
                for (int k = 0; k < 3; ++k) {
                    const float* v = tri[k] < poly.vertCount
                                         ? &t->verts[poly.verts[tri[k]] * 3]
                                         : &t->detailVerts[(pd.vertBase + tri[k] - poly.vertCount) * 3];
                    verts.insert(verts.end(), v, v + 3);
                }
                poly_of.push_back(i);
            }
        }
        py::array_t<int32_t> polys(static_cast<py::ssize_t>(poly_of.size()));
        if (!poly_of.empty()) std::memcpy(polys.mutable_data(), poly_of.data(), sizeof(int32_t) * poly_of.size());
        return py::make_tuple(to_array(verts.data(), static_cast<py::ssize_t>(verts.size() / 3)), polys);
    }

private:
    // findPath + findStraightPath into straight_; returns the corner count, 0 when incomplete.
    int straight_path(const float* a, const float* b, const float* ext) {
        dtPolyRef ra = 0, rb = 0;
        float sa[3], sb[3];
        query_->findNearestPoly(a, ext, &filter_, &ra, sa);
        query_->findNearestPoly(b, ext, &filter_, &rb, sb);
        if (!ra || !rb || islands_[nav_->decodePolyIdPoly(ra)] != islands_[nav_->decodePolyIdPoly(rb)])
            return 0;
        int n_path = 0;
        const dtStatus st = query_->findPath(ra, rb, sa, sb, &filter_, path_.data(), &n_path,
                                             static_cast<int>(path_.size()));
        if (dtStatusFailed(st) || (st & DT_PARTIAL_RESULT) || n_path == 0 || path_[n_path - 1] != rb) return 0;
        int n = 0;
        const dtStatus st2 = query_->findStraightPath(sa, sb, path_.data(), n_path, straight_.data(), nullptr,
                                                      nullptr, &n, static_cast<int>(straight_.size() / 3), 0);
        if (dtStatusFailed(st2)) return 0;
        return n;
    }

    // Flood poly links once: islands_[poly index] = component id, numbered by first poly.
    void label_islands() {
        const dtMeshTile* t = tile_ptr_;
        const int n = t->header->polyCount;
        islands_.assign(static_cast<size_t>(n), -1);
        std::vector<int> stack;
        n_islands_ = 0;
        for (int seed = 0; seed < n; ++seed) {
            if (islands_[seed] >= 0) continue;
            islands_[seed] = n_islands_;
            stack.push_back(seed);
            while (!stack.empty()) {
                const int i = stack.back();
                stack.pop_back();
                for (unsigned int l = t->polys[i].firstLink; l != DT_NULL_LINK; l = t->links[l].next) {
                    const dtPolyRef nref = t->links[l].ref;
                    if (!nref) continue;
                    const int j = static_cast<int>(nav_->decodePolyIdPoly(nref));
                    if (j >= 0 && j < n && islands_[j] < 0) {
                        islands_[j] = n_islands_;
                        stack.push_back(j);
                    }
                }
            }
            ++n_islands_;
        }
    }

    std::vector<unsigned char> tile_;
    dtNavMesh* nav_ = nullptr;
    dtNavMeshQuery* query_ = nullptr;
    dtQueryFilter filter_;
    const dtMeshTile* tile_ptr_ = nullptr;
    std::vector<dtPolyRef> path_;
    std::vector<float> straight_;
    std::vector<int32_t> islands_;
    int n_islands_ = 0;
    std::mutex mutex_;
};

// walkable: (F,) 0/1 mask (empty = all may be walkable); height_origin: NaN = no alignment.
std::unique_ptr<NavMeshCore> build(const FloatArray& vertices, const IntArray& faces, const ByteArray& walkable,
                                   float height_origin, const BuildSettings& s) {
    if (vertices.ndim() != 2 || vertices.shape(1) != 3) throw std::invalid_argument("vertices must be V x 3");
    if (faces.ndim() != 2 || faces.shape(1) != 3) throw std::invalid_argument("faces must be F x 3");
    const int nv = static_cast<int>(vertices.shape(0));
    const int nt = static_cast<int>(faces.shape(0));
    if (nv < 3 || nt < 1) throw NoSurfaceError("the mesh has no triangles");
    if (walkable.size() != 0 && walkable.size() != nt)
        throw std::invalid_argument("walkable mask must have one entry per face");
    const unsigned char* mask = walkable.size() ? walkable.data() : nullptr;
    const float* verts = vertices.data();
    const int* tris = faces.data();
    for (int i = 0; i < nt * 3; ++i)
        if (tris[i] < 0 || tris[i] >= nv) throw std::invalid_argument("a face references a missing vertex");
    for (int i = 0; i < nv * 3; ++i)
        if (!std::isfinite(verts[i])) throw std::invalid_argument("vertices contain NaN or inf");
    std::vector<unsigned char> tile;
    {
        py::gil_scoped_release release;
        rcContext ctx(false);
        RecastBuffers b;
        check(b.solid && b.chf && b.cset && b.pmesh && b.dmesh, "allocation");
        rcConfig cfg = make_config(s, verts, nv);
        if (cfg.width <= 0 || cfg.height <= 0) throw NoSurfaceError("the mesh has no horizontal extent");
        align_heights(cfg, height_origin);
        rasterize(ctx, cfg, s, b, verts, nv, tris, nt, mask);
        build_polygons(ctx, cfg, b);
        tile = create_tile(cfg, s, b);
    }
    return std::make_unique<NavMeshCore>(std::move(tile));
}

std::unique_ptr<NavMeshCore> from_data(const py::bytes& blob) {
    std::string data = blob;
    validate_tile(data);
    return std::make_unique<NavMeshCore>(std::vector<unsigned char>(data.begin(), data.end()));
}

}  // namespace

PYBIND11_MODULE(_recast, m) {
    m.doc() = "Single-tile Recast/Detour navmesh (y-up frame, metres); use hsgm.sim.navmesh instead.";
    py::register_exception<NoSurfaceError>(m, "NoSurfaceError", PyExc_ValueError);

    py::class_<BuildSettings>(m, "BuildSettings")
        .def(py::init<>())
        .def_readwrite("cell_size", &BuildSettings::cell_size)
        .def_readwrite("cell_height", &BuildSettings::cell_height)
        .def_readwrite("agent_height", &BuildSettings::agent_height)
        .def_readwrite("agent_radius", &BuildSettings::agent_radius)
        .def_readwrite("max_climb", &BuildSettings::max_climb)
        .def_readwrite("max_slope_deg", &BuildSettings::max_slope_deg)
        .def_readwrite("region_min_size", &BuildSettings::region_min_size)
        .def_readwrite("region_merge_size", &BuildSettings::region_merge_size)
        .def_readwrite("edge_max_len", &BuildSettings::edge_max_len)
        .def_readwrite("edge_max_error", &BuildSettings::edge_max_error)
        .def_readwrite("verts_per_poly", &BuildSettings::verts_per_poly)
        .def_readwrite("detail_sample_dist", &BuildSettings::detail_sample_dist)
        .def_readwrite("detail_sample_max_error", &BuildSettings::detail_sample_max_error)
        .def_readwrite("filter_low_hanging", &BuildSettings::filter_low_hanging)
        .def_readwrite("filter_ledge", &BuildSettings::filter_ledge)
        .def_readwrite("filter_low_height", &BuildSettings::filter_low_height);

    py::class_<NavMeshCore>(m, "NavMeshCore")
        .def_static("build", &build, py::arg("vertices"), py::arg("faces"), py::arg("walkable"),
                    py::arg("height_origin"), py::arg("settings"))
        .def_static("from_data", &from_data, py::arg("data"))
        .def("data", &NavMeshCore::data)
        .def_property_readonly("poly_count", &NavMeshCore::poly_count)
        .def_property_readonly("island_count", &NavMeshCore::island_count)
        .def("bounds", &NavMeshCore::bounds)
        .def("nearest", &NavMeshCore::nearest, py::arg("point"), py::arg("extents"))
        .def("is_navigable", &NavMeshCore::is_navigable, py::arg("point"), py::arg("max_dy"))
        .def("path", &NavMeshCore::path, py::arg("a"), py::arg("b"), py::arg("extents"))
        .def("geodesic", &NavMeshCore::geodesic, py::arg("a"), py::arg("b"), py::arg("extents"))
        .def("try_step", &NavMeshCore::try_step, py::arg("a"), py::arg("b"), py::arg("extents"),
             py::arg("eps"))
        .def("random_points", &NavMeshCore::random_points, py::arg("seed"), py::arg("n"))
        .def("island_of_ref", &NavMeshCore::island_of_ref, py::arg("ref"))
        .def("poly_islands", &NavMeshCore::poly_islands)
        .def("detail_triangles", &NavMeshCore::detail_triangles);
}
