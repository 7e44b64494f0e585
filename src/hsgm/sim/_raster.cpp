// Per-pixel work of the ray-cast renderer, in one pass: building rays from cached
// base-frame directions, and turning Embree hits into RGB, z-depth and instance ids
// (packed per-face colour, procedural texture factor, depth clip) for the Open3D path
// of the renderer; the Embree path (_embree.cpp) traces and shades in one pass.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

#include "_shading.h"

namespace py = pybind11;
using f32 = py::array_t<float, py::array::c_style | py::array::forcecast>;

namespace {

using namespace hsgm_shading;

// Runs body(begin, end) over [0, n) on up to hardware_concurrency threads.
template <typename F>
void parallel_for(py::ssize_t n, F body) {
  unsigned k = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  if (n < 65536 || k == 1) {
    body(0, n);
    return;
  }
  std::vector<std::thread> pool;
  py::ssize_t chunk = (n + k - 1) / k;
  for (unsigned j = 0; j < k; ++j) {
    py::ssize_t b = j * chunk, e = std::min<py::ssize_t>(n, b + chunk);
    if (b < e) pool.emplace_back(body, b, e);
  }
  for (auto& t : pool) t.join();
}

// rays_out[i] = [origin, R_z(yaw) * base[i]] for one camera's rows.
void make_rays(f32 base, float yaw, float ox, float oy, float oz,
               py::array_t<float, py::array::c_style> out) {
  auto b = base.unchecked<2>();
  auto o = out.mutable_unchecked<2>();
  if (b.shape(1) != 3 || o.shape(1) != 6 || o.shape(0) != b.shape(0))
    throw std::invalid_argument("make_rays: base must be N x 3 and out N x 6");
  const float c = std::cos(yaw), s = std::sin(yaw);
  py::gil_scoped_release release;
  parallel_for(b.shape(0), [&](py::ssize_t begin, py::ssize_t end) {
    for (py::ssize_t i = begin; i < end; ++i) {
      o(i, 0) = ox; o(i, 1) = oy; o(i, 2) = oz;
      o(i, 3) = c * b(i, 0) - s * b(i, 1);
      o(i, 4) = s * b(i, 0) + c * b(i, 1);
      o(i, 5) = b(i, 2);
    }
  });
}

// Embree hits -> rgb (N x 3 uint8), depth (N float32, 0 = none), instance (N int32, -1 = none).
void shade(py::array_t<float, py::array::c_style> rays, py::array_t<float, py::array::c_style> t_hit,
           py::array_t<uint32_t, py::array::c_style> geometry_ids,
           py::array_t<uint32_t, py::array::c_style> primitive_ids,
           py::array_t<int64_t, py::array::c_style> geometry_offsets,
           py::array_t<int32_t, py::array::c_style> geometry_instance,
           py::array_t<uint32_t, py::array::c_style> face_rgba,
           py::array_t<uint8_t, py::array::c_style> face_texture, float max_depth, uint32_t sky_rgba,
           py::array_t<uint8_t, py::array::c_style> rgb_out, py::array_t<float, py::array::c_style> depth_out,
           py::array_t<int32_t, py::array::c_style> instance_out) {
  auto r = rays.unchecked<2>();
  auto t = t_hit.unchecked<1>();
  auto g = geometry_ids.unchecked<1>();
  auto p = primitive_ids.unchecked<1>();
  auto off = geometry_offsets.unchecked<1>();
  auto gi = geometry_instance.unchecked<1>();
  auto col = face_rgba.unchecked<1>();
  auto tex = face_texture.unchecked<1>();
  auto rgb = rgb_out.mutable_unchecked<2>();
  auto dep = depth_out.mutable_unchecked<1>();
  auto ins = instance_out.mutable_unchecked<1>();
  const py::ssize_t n = t.shape(0);
  if (r.shape(0) != n || g.shape(0) != n || p.shape(0) != n || rgb.shape(0) != n || dep.shape(0) != n ||
      ins.shape(0) != n || rgb.shape(1) != 3)
    throw std::invalid_argument("shade: per-ray arrays must all have N rows");
  const uint32_t invalid = std::numeric_limits<uint32_t>::max();
  const py::ssize_t n_geom = off.shape(0), n_face = col.shape(0);
  py::gil_scoped_release release;
  parallel_for(n, [&](py::ssize_t begin, py::ssize_t end) {
  for (py::ssize_t i = begin; i < end; ++i) {
    const uint32_t gid = g(i);
    uint32_t packed = sky_rgba;
    float factor = 1.0f;
    if (gid == invalid || gid >= n_geom || !std::isfinite(t(i))) {
      dep(i) = 0.0f;
      ins(i) = -1;
    } else {
      const int64_t face = off(gid) + p(i);
      const float d = t(i);
      dep(i) = d <= max_depth ? d : 0.0f;
      ins(i) = gi(gid);
      if (face >= 0 && face < n_face) {
        packed = col(face);
        const uint8_t tx = tex(face);
        if (tx != PLAIN)
          factor = texture_factor(tx, r(i, 0) + r(i, 3) * d, r(i, 1) + r(i, 4) * d, r(i, 2) + r(i, 5) * d);
      }
    }
    write_rgb(packed, factor, rgb.mutable_data(i, 0));
  }
  });
}

}  // namespace

PYBIND11_MODULE(_raster, m) {
  m.doc() = "Per-pixel kernels of hsgm's ray-cast renderer.";
  m.def("make_rays", &make_rays, py::arg("base"), py::arg("yaw"), py::arg("ox"), py::arg("oy"), py::arg("oz"),
        py::arg("out"));
  m.def("shade", &shade);
}
