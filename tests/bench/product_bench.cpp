// The relight's products alone, one thread, at the shapes a relight gives them
// (core/src/runtime/SmallProduct.h, Bf16Product.h): what mrt_kernels_bench's stage counters
// spend their time in, without the stages' gathers, writes and threads.
//   product_bench --benchmark_min_time=0.2 [--benchmark_filter=project]
// Shapes (resolution 8: 324 vertices, padded to 336; k 16 and fields of 16 per open side):
//   project      [P; Q + G P] (k + 16 S rows, 324 deep) times a slice's direct light (3 x 48
//                cells), S = 2 (corridor), 4 (crossing); k 22 with S = 2 (CEDEC's k)
//   reconstruct  [R | Pin] (336 rows, k + 16 S deep) times the slice's states
//   exchange     X (16 S square) times a run of 8 cells' fields, three channels, added
// Counters: GFLOP/s (a multiply-add is 2), against the machine's single-thread FMA peak that
// `mrt bench` measures (about 210-230 GFLOP/s 16 wide on this VM).
#include "runtime/Bf16Product.h"
#include "runtime/SmallProduct.h"

#include <benchmark/benchmark.h>

#include <Eigen/Core>

using namespace mrt;

namespace {

/// An operator of rows x inner stored as the solver stores it: rows padded to 16 (every
/// column on 64 bytes), used through topRows(rows).
Eigen::MatrixXf paddedOperator(int rows, int inner) {
    Eigen::MatrixXf a = Eigen::MatrixXf::Zero((rows + 15) / 16 * 16, inner);
    a.topRows(rows).setRandom();
    return a;
}

void setFlops(benchmark::State& state, double flops) {
    state.counters["GFLOP/s"] =
        benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

/// Float product: rows x inner times inner x cols into a fresh (=) or existing (+=) output.
void floatProduct(benchmark::State& state, bool add) {
    const int rows = static_cast<int>(state.range(0)), inner = static_cast<int>(state.range(1)),
              cols = static_cast<int>(state.range(2));
    const Eigen::MatrixXf a = paddedOperator(rows, inner);
    const Eigen::MatrixXf b = Eigen::MatrixXf::Random(inner, cols);
    Eigen::MatrixXf out = Eigen::MatrixXf::Zero(a.rows(), cols);
    for (auto _ : state) {
        auto o = out.topRows(rows);
        if (add)
            small_product::addProduct(a.topRows(rows), b, o);
        else
            small_product::setProduct(a.topRows(rows), b, o);
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    setFlops(state, 2.0 * rows * inner * cols);
}

/// The same in bfloat16 (operator packed once, the right side rounded per product).
void bf16Product(benchmark::State& state) {
    const int rows = static_cast<int>(state.range(0)), inner = static_cast<int>(state.range(1)),
              cols = static_cast<int>(state.range(2));
    const bf16::PackedMatrix a = bf16::pack(paddedOperator(rows, inner).topRows(rows));
    const Eigen::MatrixXf b = Eigen::MatrixXf::Random(inner, cols);
    Eigen::MatrixXf out(rows, cols);
    for (auto _ : state) {
        bf16::setProduct(a, b, out);
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    setFlops(state, 2.0 * rows * inner * cols);
}

void project(benchmark::State& state) { floatProduct(state, false); }
void reconstruct(benchmark::State& state) { floatProduct(state, false); }
void exchange(benchmark::State& state) { floatProduct(state, true); }

} // namespace

// rows, inner, cols
BENCHMARK(project)->Args({48, 324, 144})->Args({80, 324, 144})->Args({54, 324, 144})
    ->Args({48, 324, 3})->Unit(benchmark::kMicrosecond);
BENCHMARK(reconstruct)->Args({336, 48, 144})->Args({336, 80, 144})->Args({336, 54, 144})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(exchange)->Args({32, 32, 24})->Args({64, 64, 24})->Unit(benchmark::kMicrosecond);
BENCHMARK(bf16Product)->Name("project_bf16")->Args({48, 324, 144})->Args({54, 324, 144})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(bf16Product)->Name("reconstruct_bf16")->Args({336, 48, 144})->Args({336, 54, 144})
    ->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
