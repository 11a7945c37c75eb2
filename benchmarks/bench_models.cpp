// benchmarks/bench_models.cpp — nanoseconds per point of project, project
// with both Jacobians, and unproject, for every model in conica's registry.
//
// Each benchmark runs one model over a batch of kBatchSize points (or pixels)
// that it maps validly, generated once from a fixed seed, and writes its
// results to output arrays laid out as the Python binding writes them
// (cpp/python/module.cpp): the loop timed here is the loop Python calls.
// The counter ns_per_point is CPU time per point. benchmarks/run_models.py
// runs this program and writes the numbers to docs/benchmarks.md.
//
// batch_OPERATION/ISA/MODEL runs the batch API (conica/batch.hpp) on one
// thread over the same kBatchSize points with each instruction set this CPU
// has, forced by conica::set_batch_isa. The large_* benchmarks run the batch
// API as the binding calls it (threads included, the default ISA; for the
// vectorised models also each narrower ISA, large_OPERATION/ISA/MODEL) over
// kLargeBatchSize points, the Python benchmark's batch size, in wall time;
// memory_floor/* moves the same bytes with the same threads and no
// arithmetic: what a call would cost if its arithmetic were free.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "conica/conica.hpp"
#include "model_samples.hpp"

namespace {

using conica::Mat23;
using conica::Mat2N;
using conica::Vec2;
using conica::Vec3;

constexpr int kBatchSize = 4096;
constexpr int kLargeBatchSize = 1000000;  // bench_models_python.py's N_POINTS
constexpr std::uint64_t kSeed = 2016;

/// A representative camera of each model and its image size: published
/// calibrations, or cameras derived from them, for the models below
/// (benchmarks/bench_models_python.py uses the same cameras); any other
/// registered model is timed on the first sample of its entry in
/// tests/fixtures/models.json (typical_camera).
template <typename Camera>
struct Typical;

// Basalt's EUCM calibration of TUM-VI cam0 at 512x512
// (../shared/data/tumvi_euroc_aprilgrid_frames/reference_basalt/tumvi_512_eucm_calib.json).
template <>
struct Typical<conica::EUCM<double>> {
  static constexpr std::array<double, 6> kParams = {191.148, 191.132, 254.959, 256.882, 0.6291, 1.0418};
  static constexpr int kWidth = 512, kHeight = 512;
};

// The UCM nearest that lens: xi = alpha / (1 - alpha), f_ucm = f_eucm (1 + xi)
// (ARCHITECTURE.md, the paper's UCM-EUCM relation at beta = 1).
template <>
struct Typical<conica::UCM<double>> {
  static constexpr double kXi = 0.6291 / (1 - 0.6291);
  static constexpr std::array<double, 5> kParams = {191.148 * (1 + kXi), 191.132 * (1 + kXi), 254.959, 256.882, kXi};
  static constexpr int kWidth = 512, kHeight = 512;
};

// That UCM with a small made-up distortion layer (eq. 7): radial k1, k2 and
// tangential k4, k5; k3 = 0 because OpenCV's omnidir, the Python peer, has none.
template <>
struct Typical<conica::UCMD<double>> {
  static constexpr double kXi = Typical<conica::UCM<double>>::kXi;
  static constexpr std::array<double, 10> kParams = {
      191.148 * (1 + kXi), 191.132 * (1 + kXi), 254.959, 256.882, kXi, -0.05, 0.01, 0.0, 2e-4, -1e-4};
  static constexpr int kWidth = 512, kHeight = 512;
};

// Basalt's Double Sphere calibration of TUM-VI cam0 at 512x512
// (reference_basalt/tumvi_512_ds_calib.json).
template <>
struct Typical<conica::DoubleSphere<double>> {
  static constexpr std::array<double, 6> kParams = {158.286, 158.274, 254.961, 256.889, -0.17213, 0.59312};
  static constexpr int kWidth = 512, kHeight = 512;
};

// conica's own EUCMT calibration of OpenCV's fisheye stereo set, left camera,
// 1280x800 (`conica calibrate opencv_fisheye_stereo_jy/left --cols 8 --rows 6
// --square 0.0244 --model eucmt`, RMS 0.2176 px; docs/calibration.md).
template <>
struct Typical<conica::EUCMT<double>> {
  static constexpr std::array<double, 8> kParams = {562.995,  564.877, 619.142,    379.140,
                                                    0.633096, 1.06132, 0.00383843, -0.00193870};
  static constexpr int kWidth = 1280, kHeight = 800;
};

// OpenCV's cv::fisheye::calibrate on its own fisheye stereo set, left camera,
// 1280x800 (../shared/data/README.md).
template <>
struct Typical<conica::KannalaBrandt4<double>> {
  static constexpr std::array<double, 8> kParams = {558.478,    560.507,    620.459,   381.939,
                                                    -0.0014613, -0.0032986, 0.0060576, -0.0037421};
  static constexpr int kWidth = 1280, kHeight = 800;
};

// OpenCV's sample stereo calibration, left camera, 640x480, five distortion
// terms (../shared/data/opencv_samples_stereo_pinhole/left_intrinsics.yml).
template <>
struct Typical<conica::Pinhole<double>> {
  static constexpr std::array<double, 12> kParams = {535.91573,   535.91573,    342.28315,    235.57083,
                                                     -0.26637261, -0.038588899, 0.0017831947, -0.00028122100,
                                                     0.23839153,  0.0,          0.0,          0.0};
  static constexpr int kWidth = 640, kHeight = 480;
};

template <typename Camera, typename = void>
struct HasTypical : std::false_type {};
template <typename Camera>
struct HasTypical<Camera, std::void_t<decltype(Typical<Camera>::kParams)>> : std::true_type {};

/// The camera a model is timed on: its Typical above, or else its first fixture sample.
template <typename Camera>
conica_test::Sample typical_camera() {
  if constexpr (HasTypical<Camera>::value) {
    using T = Typical<Camera>;
    return {Camera::kName, std::vector<double>(T::kParams.begin(), T::kParams.end()), T::kWidth, T::kHeight, false};
  } else {
    return conica_test::samples_of(Camera::kName).front();
  }
}

/// One model's camera and a batch of points and pixels, row-major.
template <typename Camera>
struct Fixture {
  Camera camera;
  std::vector<double> points;  // count x 3
  std::vector<double> pixels;  // count x 2
};

/// Pixels drawn uniformly over the image that unproject validly, and points
/// at random depths on their rays that project validly: what a real image gives.
template <typename Camera>
std::shared_ptr<const Fixture<Camera>> make_fixture(int count) {
  const conica_test::Sample typical = typical_camera<Camera>();
  typename Camera::Params params;
  for (int i = 0; i < Camera::kNumParams; ++i) params[i] = typical.params[i];
  std::string why;
  if (!Camera::params_valid(params, &why)) throw std::invalid_argument(std::string(Camera::kName) + ": " + why);
  auto f = std::make_shared<Fixture<Camera>>(Fixture<Camera>{Camera(params), {}, {}});

  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> u(-0.5, typical.width - 0.5), v(-0.5, typical.height - 0.5);
  std::uniform_real_distribution<double> depth(0.5, 20.0);
  const int max_draws = 100 * count;
  for (int draw = 0; draw < max_draws && f->pixels.size() < 2 * size_t(count); ++draw) {
    const Vec2<double> uv(u(rng), v(rng));
    Vec3<double> ray;
    if (!f->camera.unproject(uv, ray)) continue;
    const Vec3<double> X = depth(rng) * ray;
    Vec2<double> reprojected;
    if (!f->camera.project(X, reprojected)) continue;
    f->points.insert(f->points.end(), X.data(), X.data() + 3);
    f->pixels.insert(f->pixels.end(), uv.data(), uv.data() + 2);
  }
  if (f->pixels.size() < 2 * size_t(count)) {
    throw std::runtime_error(std::string(Camera::kName) + ": fewer than " + std::to_string(count) + " of " +
                             std::to_string(max_draws) + " random pixels map validly");
  }
  return f;
}

/// items_per_second, and ns_per_point = CPU time / (iterations x kBatchSize)
/// in ns: the rate of kBatchSize * 1e-9 "items" per iteration, inverted. (The
/// console prints every inverted counter with an "s" suffix; the value is ns.)
void report_per_point(benchmark::State& state, int batch_size = kBatchSize) {
  state.SetItemsProcessed(state.iterations() * batch_size);
  state.counters["ns_per_point"] = benchmark::Counter(
      batch_size * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

template <typename Camera>
void bench_project(benchmark::State& state, const Fixture<Camera>& f) {
  std::vector<double> uv(2 * kBatchSize);
  std::vector<char> valid(kBatchSize);
  for (auto _ : state) {
    for (int i = 0; i < kBatchSize; ++i) {
      Vec2<double> q;
      valid[i] = f.camera.project(Eigen::Map<const Vec3<double>>(f.points.data() + 3 * i), q);
      Eigen::Map<Vec2<double>>(uv.data() + 2 * i) = q;
    }
    benchmark::DoNotOptimize(uv.data());
    benchmark::DoNotOptimize(valid.data());
    benchmark::ClobberMemory();
  }
  report_per_point(state);
}

template <typename Camera>
void bench_project_jacobians(benchmark::State& state, const Fixture<Camera>& f) {
  constexpr int N = Camera::kNumParams;
  std::vector<double> uv(2 * kBatchSize), d_uv_d_X(6 * kBatchSize), d_uv_d_params(2 * N * kBatchSize);
  std::vector<char> valid(kBatchSize);
  // Declared outside the row loop, as the binding's loop does (and initialised:
  // GCC 12 cannot see that project writes them for these valid points).
  Mat23<double> dX = Mat23<double>::Zero();
  Mat2N<double, N> dP = Mat2N<double, N>::Zero();
  for (auto _ : state) {
    for (int i = 0; i < kBatchSize; ++i) {
      Vec2<double> q;
      valid[i] = f.camera.project(Eigen::Map<const Vec3<double>>(f.points.data() + 3 * i), q, &dX, &dP);
      Eigen::Map<Vec2<double>>(uv.data() + 2 * i) = q;
      Eigen::Map<Mat23<double>>(d_uv_d_X.data() + 6 * i) = dX;
      Eigen::Map<Mat2N<double, N>>(d_uv_d_params.data() + 2 * N * i) = dP;
    }
    benchmark::DoNotOptimize(uv.data());
    benchmark::DoNotOptimize(d_uv_d_X.data());
    benchmark::DoNotOptimize(d_uv_d_params.data());
    benchmark::DoNotOptimize(valid.data());
    benchmark::ClobberMemory();
  }
  report_per_point(state);
}

template <typename Camera>
void bench_unproject(benchmark::State& state, const Fixture<Camera>& f) {
  std::vector<double> rays(3 * kBatchSize);
  std::vector<char> valid(kBatchSize);
  for (auto _ : state) {
    for (int i = 0; i < kBatchSize; ++i) {
      Vec3<double> ray;
      valid[i] = f.camera.unproject(Eigen::Map<const Vec2<double>>(f.pixels.data() + 2 * i), ray);
      Eigen::Map<Vec3<double>>(rays.data() + 3 * i) = ray;
    }
    benchmark::DoNotOptimize(rays.data());
    benchmark::DoNotOptimize(valid.data());
    benchmark::ClobberMemory();
  }
  report_per_point(state);
}

/// Runs the batch calls with `isa` while it lives, then the previous one again.
struct WithIsa {
  explicit WithIsa(conica::BatchIsa isa) { conica::set_batch_isa(isa); }
  ~WithIsa() { conica::set_batch_isa(saved); }
  WithIsa(const WithIsa&) = delete;
  WithIsa& operator=(const WithIsa&) = delete;
  conica::BatchIsa saved = conica::batch_isa();
};

/// project_batch over the points (outputs reused, as numpy's allocator reuses
/// freed memory of the same size) with `isa`, on max_threads threads (0: every core).
template <typename Camera>
void bench_batch_project(benchmark::State& state, const Fixture<Camera>& f, conica::BatchIsa isa,
                         unsigned max_threads) {
  const WithIsa with(isa);
  const size_t n = f.points.size() / 3;
  std::vector<double> uv(2 * n);
  std::unique_ptr<bool[]> valid(new bool[n]);
  for (auto _ : state) {
    conica::project_batch(f.camera, f.points.data(), n, uv.data(), valid.get(), max_threads);
    benchmark::ClobberMemory();
  }
  report_per_point(state, int(n));
}

/// unproject_batch over the pixels, as bench_batch_project.
template <typename Camera>
void bench_batch_unproject(benchmark::State& state, const Fixture<Camera>& f, conica::BatchIsa isa,
                           unsigned max_threads) {
  const WithIsa with(isa);
  const size_t n = f.pixels.size() / 2;
  std::vector<double> rays(3 * n);
  std::unique_ptr<bool[]> valid(new bool[n]);
  for (auto _ : state) {
    conica::unproject_batch(f.camera, f.pixels.data(), n, rays.data(), valid.get(), max_threads);
    benchmark::ClobberMemory();
  }
  report_per_point(state, int(n));
}

/// Reads IN doubles and writes OUT doubles and one bool per row, split over
/// the threads as the binding splits them: a batch call's memory traffic.
template <int IN, int OUT>
void bench_memory_floor(benchmark::State& state, const std::vector<double>& input) {
  const size_t n = input.size() / IN;
  std::vector<double> output(OUT * n);
  std::unique_ptr<bool[]> valid(new bool[n]);
  const double* in = input.data();
  double* out = output.data();
  bool* flags = valid.get();
  for (auto _ : state) {
    conica::parallel_rows(n, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) {
        for (int k = 0; k < OUT; ++k) out[OUT * i + k] = in[IN * i + k % IN];
        flags[i] = in[IN * i + IN - 1] > 0;
      }
    });
    benchmark::ClobberMemory();
  }
  report_per_point(state, int(n));
}

/// memory_floor/project and memory_floor/unproject over the EUCM camera's
/// large batch: the traffic of its project (3 doubles in, 2 and a bool out)
/// and unproject (2 in, 3 and a bool out).
void register_memory_floors(const std::shared_ptr<const Fixture<conica::EUCM<double>>>& large) {
  benchmark::RegisterBenchmark("memory_floor/project", [large](benchmark::State& s) {
    bench_memory_floor<3, 2>(s, large->points);
  })->UseRealTime();
  benchmark::RegisterBenchmark("memory_floor/unproject", [large](benchmark::State& s) {
    bench_memory_floor<2, 3>(s, large->pixels);
  })->UseRealTime();
}

/// Registers OPERATION/MODEL for the three operations of one model (the
/// scalar model's loop), batch_project/ISA/MODEL and batch_unproject/ISA/MODEL
/// for every available ISA (one thread), large_project/MODEL and
/// large_unproject/MODEL (the default ISA, every core) and, for a vectorised
/// model, large_project/ISA/MODEL for the narrower ISAs (and for EUCM the
/// memory floors over its large batch).
template <typename Camera>
void register_model() {
  const auto f = make_fixture<Camera>(kBatchSize);
  const auto large = make_fixture<Camera>(kLargeBatchSize);
  const std::string name = Camera::kName;
  benchmark::RegisterBenchmark(("project/" + name).c_str(), [f](benchmark::State& s) { bench_project(s, *f); });
  benchmark::RegisterBenchmark(("project_jacobians/" + name).c_str(),
                               [f](benchmark::State& s) { bench_project_jacobians(s, *f); });
  benchmark::RegisterBenchmark(("unproject/" + name).c_str(), [f](benchmark::State& s) { bench_unproject(s, *f); });
  const conica::BatchIsa widest = conica::batch_isa();
  for (conica::BatchIsa isa : conica::available_batch_isas()) {
    const std::string tag = std::string(conica::to_string(isa)) + "/" + name;
    benchmark::RegisterBenchmark(("batch_project/" + tag).c_str(),
                                 [f, isa](benchmark::State& s) { bench_batch_project(s, *f, isa, 1); });
    benchmark::RegisterBenchmark(("batch_unproject/" + tag).c_str(),
                                 [f, isa](benchmark::State& s) { bench_batch_unproject(s, *f, isa, 1); });
    if (isa == widest || !conica::batch_detail::kHasKernels<Camera>) continue;
    benchmark::RegisterBenchmark(("large_project/" + tag).c_str(), [large, isa](benchmark::State& s) {
      bench_batch_project(s, *large, isa, 0);
    })->UseRealTime();
    benchmark::RegisterBenchmark(("large_unproject/" + tag).c_str(), [large, isa](benchmark::State& s) {
      bench_batch_unproject(s, *large, isa, 0);
    })->UseRealTime();
  }
  benchmark::RegisterBenchmark(("large_project/" + name).c_str(), [large, widest](benchmark::State& s) {
    bench_batch_project(s, *large, widest, 0);
  })->UseRealTime();
  benchmark::RegisterBenchmark(("large_unproject/" + name).c_str(), [large, widest](benchmark::State& s) {
    bench_batch_unproject(s, *large, widest, 0);
  })->UseRealTime();
  if constexpr (std::is_same_v<Camera, conica::EUCM<double>>) register_memory_floors(large);
}

const char* compiler() {
#if defined(__clang__)
  return "clang " __clang_version__;
#elif defined(__GNUC__)
  return "GCC " __VERSION__;
#else
  return "unknown";
#endif
}

}  // namespace

int main(int argc, char** argv) {
  try {
    conica::Models::for_each([](auto entry) { register_model<typename decltype(entry)::template Model<double>>(); });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_models: %s\n", e.what());
    return 1;
  }
  benchmark::AddCustomContext("conica_compiler", compiler());
  benchmark::AddCustomContext("conica_build_type", CONICA_BENCH_BUILD_TYPE);
  benchmark::AddCustomContext("conica_cxx_flags", CONICA_BENCH_CXX_FLAGS);
  benchmark::AddCustomContext("conica_eigen", std::to_string(EIGEN_WORLD_VERSION) + "." +
                                                  std::to_string(EIGEN_MAJOR_VERSION) + "." +
                                                  std::to_string(EIGEN_MINOR_VERSION));
  benchmark::AddCustomContext("conica_benchmark_library", CONICA_BENCH_LIBRARY_VERSION);
  benchmark::AddCustomContext("conica_batch_size", std::to_string(kBatchSize));
  benchmark::AddCustomContext("conica_large_batch_size", std::to_string(kLargeBatchSize));
  benchmark::AddCustomContext("conica_batch_isa", conica::to_string(conica::batch_isa()));
  benchmark::AddCustomContext("conica_threads", std::to_string(std::max(1u, std::thread::hardware_concurrency())));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
