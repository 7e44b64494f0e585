// The renderer's Embree path: one BVH per scene (Embree 3, Debian's libembree-dev), and
// rendering of a camera rig in one pass per pixel (ray from the cached base-frame direction,
// trace, shade), in tiles over std::threads with the GIL released. A `Bvh` is immutable once
// built, so any number of threads (and renderers) may trace it at once.
#include <embree3/rtcore.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "_shading.h"

namespace py = pybind11;

namespace {

using namespace hsgm_shading;

template <typename T>
using carray = py::array_t<T, py::array::c_style>;

constexpr uint32_t kInvalid = RTC_INVALID_GEOMETRY_ID;
constexpr float kInf = std::numeric_limits<float>::infinity();

std::string error_name(RTCError e) {
  switch (e) {
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    default: return "error " + std::to_string(static_cast<int>(e));
  }
}

void check(RTCDevice device, const char* what) {
  const RTCError e = device ? rtcGetDeviceError(device) : rtcGetDeviceError(nullptr);
  if (e != RTC_ERROR_NONE) throw std::runtime_error(std::string("embree: ") + what + " failed: " + error_name(e));
}

// CPU seconds the calling thread has used.
inline double thread_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Runs body(tile) for tile in [0, n_tiles) on n_threads threads (the caller is one of them);
// tiles are handed out one at a time, so a thread slowed by a busy core takes fewer.
// Returns the CPU seconds all of them spent in it.
template <typename F>
double run_tiles(int64_t n_tiles, int n_threads, F body) {
  std::atomic<int64_t> next{0};
  std::atomic<int64_t> cpu_ns{0};
  auto worker = [&]() {
    const double c0 = thread_cpu_s();
    for (int64_t t = next.fetch_add(1); t < n_tiles; t = next.fetch_add(1)) body(t);
    cpu_ns.fetch_add(static_cast<int64_t>((thread_cpu_s() - c0) * 1e9));
  };
  const int extra = static_cast<int>(std::min<int64_t>(std::max(1, n_threads), n_tiles)) - 1;
  std::vector<std::thread> pool;
  pool.reserve(std::max(0, extra));
  for (int j = 0; j < extra; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return 1e-9 * static_cast<double>(cpu_ns.load());
}

// Lane j of a packet: the query from (ox, oy, oz) along (dx, dy, dz) over [0, inf).
inline void set_lane(RTCRayHit8& rh, int j, float ox, float oy, float oz, float dx, float dy, float dz) {
  rh.ray.org_x[j] = ox; rh.ray.org_y[j] = oy; rh.ray.org_z[j] = oz; rh.ray.tnear[j] = 0.0f;
  rh.ray.dir_x[j] = dx; rh.ray.dir_y[j] = dy; rh.ray.dir_z[j] = dz; rh.ray.time[j] = 0.0f;
  rh.ray.tfar[j] = kInf; rh.ray.mask[j] = 0xFFFFFFFFu; rh.ray.id[j] = j; rh.ray.flags[j] = 0;
  rh.hit.geomID[j] = kInvalid; rh.hit.primID[j] = kInvalid; rh.hit.instID[0][j] = kInvalid;
}

// Colour, z-depth and instance of one pixel from its hit (t = inf / prim invalid: nothing hit).
struct Shader {
  const uint32_t* face_rgba;
  const uint8_t* face_texture;
  const int32_t* face_instance;
  int64_t n_faces;
  uint32_t sky;
  uint8_t* rgb;
  float* depth;
  int32_t* instance;

  inline void operator()(int64_t i, uint32_t prim, float t, float max_depth, float ox, float oy, float oz,
                         float dx, float dy, float dz) const {
    uint32_t packed = sky;
    float factor = 1.0f;
    if (prim == kInvalid || static_cast<int64_t>(prim) >= n_faces || !std::isfinite(t)) {
      depth[i] = 0.0f;
      instance[i] = -1;
    } else {
      depth[i] = t <= max_depth ? t : 0.0f;
      instance[i] = face_instance[prim];
      packed = face_rgba[prim];
      const uint8_t tx = face_texture[prim];
      if (tx != PLAIN) factor = texture_factor(tx, ox + dx * t, oy + dy * t, oz + dz * t);
    }
    write_rgb(packed, factor, rgb + 3 * i);
  }
};

class Bvh {
 public:
  Bvh(carray<float> vertices, carray<uint32_t> faces, const std::string& quality) {
    auto v = vertices.unchecked<2>();
    auto f = faces.unchecked<2>();
    if (v.shape(1) != 3 || f.shape(1) != 3) throw std::invalid_argument("Bvh: vertices and faces must be N x 3");
    n_faces_ = f.shape(0);
    const py::ssize_t n_vertices = v.shape(0);
    for (py::ssize_t i = 0; i < n_faces_; ++i)
      for (int k = 0; k < 3; ++k)
        if (f(i, k) >= static_cast<uint32_t>(n_vertices))
          throw std::invalid_argument("Bvh: face " + std::to_string(i) + " references vertex " +
                                      std::to_string(f(i, k)) + " of " + std::to_string(n_vertices));
    RTCBuildQuality q;
    if (quality == "low") q = RTC_BUILD_QUALITY_LOW;
    else if (quality == "medium") q = RTC_BUILD_QUALITY_MEDIUM;
    else if (quality == "high") q = RTC_BUILD_QUALITY_HIGH;
    else throw std::invalid_argument("Bvh: quality must be low, medium or high, got '" + quality + "'");

    device_ = rtcNewDevice("verbose=0");
    if (!device_) check(nullptr, "rtcNewDevice");
    try {
      build(vertices, faces, q);
    } catch (...) {  // the destructor of a half-made object does not run
      release();
      throw;
    }
  }

  ~Bvh() { release(); }

  Bvh(const Bvh&) = delete;
  Bvh& operator=(const Bvh&) = delete;

  double build_ms() const { return build_ms_; }
  int64_t n_faces() const { return n_faces_; }

  // Nearest hits of (N, 6) rays [origin, direction]: t (inf: none) and face index (invalid: none),
  // traced in packets of 8 consecutive rays; `coherent`: neighbours are alike (rays of an image).
  void intersect(carray<float> rays, carray<float> t_out, carray<uint32_t> face_out, int n_threads,
                 bool coherent) const {
    auto r = rays.unchecked<2>();
    auto t = t_out.mutable_unchecked<1>();
    auto face = face_out.mutable_unchecked<1>();
    const int64_t n = r.shape(0);
    if (r.shape(1) != 6 || t.shape(0) != n || face.shape(0) != n)
      throw std::invalid_argument("intersect: rays must be N x 6, t_out and face_out N");
    constexpr int64_t kTile = 4096;
    py::gil_scoped_release nogil;
    run_tiles((n + kTile - 1) / kTile, n_threads, [&](int64_t tile) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      if (coherent) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      alignas(32) RTCRayHit8 rh;
      alignas(32) int valid[8];
      for (int64_t i0 = tile * kTile, end = std::min(n, i0 + kTile); i0 < end; i0 += 8) {
        for (int j = 0; j < 8; ++j) {
          const int64_t i = std::min(i0 + j, end - 1);
          valid[j] = i0 + j < end ? -1 : 0;
          set_lane(rh, j, r(i, 0), r(i, 1), r(i, 2), r(i, 3), r(i, 4), r(i, 5));
        }
        rtcIntersect8(valid, scene_, &ctx, &rh);
        for (int j = 0; j < 8 && i0 + j < end; ++j) {
          const bool hit = rh.hit.geomID[j] != kInvalid;
          t(i0 + j) = hit ? rh.ray.tfar[j] : kInf;
          face(i0 + j) = hit ? rh.hit.primID[j] : kInvalid;
        }
      }
    });
  }

  // All cameras of a rig for one pose; returns the CPU seconds its threads spent tracing and shading. Camera k owns pixels [starts[k], starts[k+1]) of the
  // outputs, rows of widths[k]; its rays start at origins[k] with directions R_z(yaw) * base[i].
  // Tiles are 4 rows of one camera, traced as 4 x 2 packets of 8 coherent rays (measured: 1.6x
  // faster than ray by ray on AVX2, Embree's native packet width there).
  double render(carray<float> base, carray<int64_t> starts, carray<int32_t> widths, carray<float> origins, float yaw,
              carray<float> max_depth, carray<uint32_t> face_rgba, carray<uint8_t> face_texture,
              carray<int32_t> face_instance, uint32_t sky, carray<uint8_t> rgb_out, carray<float> depth_out,
              carray<int32_t> instance_out, int n_threads) const {
    auto b = base.unchecked<2>();
    auto st = starts.unchecked<1>();
    auto w = widths.unchecked<1>();
    auto o = origins.unchecked<2>();
    auto md = max_depth.unchecked<1>();
    const int64_t n = b.shape(0), k_cams = w.shape(0);
    if (b.shape(1) != 3 || st.shape(0) != k_cams + 1 || o.shape(0) != k_cams || o.shape(1) != 3 ||
        md.shape(0) != k_cams || st(0) != 0 || st(k_cams) != n)
      throw std::invalid_argument("render: base N x 3, starts K + 1 (0 .. N), widths, origins K x 3, max_depth K");
    if (rgb_out.ndim() != 2 || rgb_out.shape(0) != n || rgb_out.shape(1) != 3 || depth_out.size() != n ||
        instance_out.size() != n)
      throw std::invalid_argument("render: rgb_out must be N x 3, depth_out and instance_out N");
    if (face_rgba.size() != n_faces_ || face_texture.size() != n_faces_ || face_instance.size() != n_faces_)
      throw std::invalid_argument("render: the face tables must have one entry per BVH face");
    constexpr int64_t kTileRows = 4;
    std::vector<int64_t> tile_cam, tile_row;  // first row of each tile and its camera
    for (int64_t k = 0; k < k_cams; ++k) {
      const int64_t count = st(k + 1) - st(k);
      if (w(k) <= 0 || count < 0 || count % w(k) != 0)
        throw std::invalid_argument("render: camera " + std::to_string(k) + " has no whole rows");
      for (int64_t row = 0; row < count / w(k); row += kTileRows) {
        tile_cam.push_back(k);
        tile_row.push_back(row);
      }
    }
    const Shader shade{face_rgba.data(), face_texture.data(), face_instance.data(), n_faces_, sky,
                       rgb_out.mutable_data(), depth_out.mutable_data(), instance_out.mutable_data()};
    const float c = std::cos(yaw), s = std::sin(yaw);
    py::gil_scoped_release nogil;
    return run_tiles(static_cast<int64_t>(tile_cam.size()), n_threads, [&](int64_t tile) {
      const int64_t k = tile_cam[tile], row0 = tile_row[tile], width = w(k), start = st(k);
      const int64_t rows = std::min(kTileRows, (st(k + 1) - start) / width - row0);
      const float ox = o(k, 0), oy = o(k, 1), oz = o(k, 2), max_d = md(k);
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      alignas(32) RTCRayHit8 rh;
      alignas(32) int valid[8];
      int64_t index[8];
      for (int64_t y0 = row0; y0 < row0 + rows; y0 += 2) {
        for (int64_t x0 = 0; x0 < width; x0 += 4) {
          for (int j = 0; j < 8; ++j) {
            const int64_t x = x0 + (j & 3), y = y0 + (j >> 2);
            const bool in = x < width && y < row0 + rows;
            valid[j] = in ? -1 : 0;
            const int64_t i = in ? start + y * width + x : start;
            index[j] = i;
            set_lane(rh, j, ox, oy, oz, c * b(i, 0) - s * b(i, 1), s * b(i, 0) + c * b(i, 1), b(i, 2));
          }
          rtcIntersect8(valid, scene_, &ctx, &rh);
          for (int j = 0; j < 8; ++j) {
            if (!valid[j]) continue;
            const bool hit = rh.hit.geomID[j] != kInvalid;
            shade(index[j], hit ? rh.hit.primID[j] : kInvalid, hit ? rh.ray.tfar[j] : kInf, max_d, ox, oy, oz,
                  rh.ray.dir_x[j], rh.ray.dir_y[j], rh.ray.dir_z[j]);
          }
        }
      }
    });
  }

 private:
  void build(const carray<float>& vertices, const carray<uint32_t>& faces, RTCBuildQuality q) {
    const py::ssize_t n_vertices = vertices.shape(0);
    scene_ = rtcNewScene(device_);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);  // watertight edges, as Open3D's RaycastingScene
    rtcSetSceneBuildQuality(scene_, q);
    check(device_, "rtcNewScene");
    if (n_faces_ > 0) {
      RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      rtcSetGeometryBuildQuality(geom, q);
      // Embree-owned buffers (padded for its vector loads): the BVH outlives the arrays it came from.
      auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                              3 * sizeof(float), n_vertices));
      auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(uint32_t), n_faces_));
      check(device_, "rtcSetNewGeometryBuffer");
      std::memcpy(vb, vertices.data(), sizeof(float) * 3 * n_vertices);
      std::memcpy(ib, faces.data(), sizeof(uint32_t) * 3 * n_faces_);
      rtcCommitGeometry(geom);
      rtcAttachGeometry(scene_, geom);
      rtcReleaseGeometry(geom);
      check(device_, "geometry commit");
    }
    {
      py::gil_scoped_release nogil;
      const auto t0 = std::chrono::steady_clock::now();
      rtcCommitScene(scene_);
      build_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    check(device_, "rtcCommitScene (BVH build)");
  }

  void release() {
    if (scene_) rtcReleaseScene(scene_);
    if (device_) rtcReleaseDevice(device_);
    scene_ = nullptr;
    device_ = nullptr;
  }

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  int64_t n_faces_ = 0;
  double build_ms_ = 0.0;
};

}  // namespace

PYBIND11_MODULE(_embree, m) {
  m.doc() = "Embree 3 BVH and the fused trace-and-shade kernel of hsgm's renderer.";
  py::class_<Bvh>(m, "Bvh")
      .def(py::init<carray<float>, carray<uint32_t>, const std::string&>(), py::arg("vertices"), py::arg("faces"),
           py::arg("quality") = "medium")
      .def_property_readonly("build_ms", &Bvh::build_ms)
      .def_property_readonly("n_faces", &Bvh::n_faces)
      .def("intersect", &Bvh::intersect, py::arg("rays"), py::arg("t_out"), py::arg("face_out"),
           py::arg("n_threads"), py::arg("coherent") = true)
      .def("render", &Bvh::render, py::arg("base"), py::arg("starts"), py::arg("widths"), py::arg("origins"),
           py::arg("yaw"), py::arg("max_depth"), py::arg("face_rgba"), py::arg("face_texture"),
           py::arg("face_instance"), py::arg("sky"), py::arg("rgb_out"), py::arg("depth_out"),
           py::arg("instance_out"), py::arg("n_threads"));
  m.attr("EMBREE_VERSION") = RTC_VERSION_STRING;
}
