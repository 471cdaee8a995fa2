// The execution policy (engine/core/exec.hpp, engine/core/parallel.hpp): the thread count is applied
// inside the library, seen from within the loop bodies; the serial path starts no parallel region; and
// mm::parallel_sort (engine/core/parallel_sort.hpp) sorts as std::sort does.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <set>
#include <thread>

#include "engine/core/parallel.hpp"
#include "engine/core/parallel_sort.hpp"

using namespace mm;

namespace {

// The largest arena concurrency seen by any body call, and the distinct threads that ran bodies.
struct Seen {
  std::mutex mu;
  int concurrency = 0;
  std::set<std::thread::id> threads;
  void record() {
    std::lock_guard<std::mutex> lock(mu);
    concurrency = std::max(concurrency, tbb::this_task_arena::max_concurrency());
    threads.insert(std::this_thread::get_id());
  }
};

}  // namespace

TEST(Exec, ThreadCountIsAppliedInsideEveryPrimitive) {
  for (int threads : {1, 2, 3}) {
    SCOPED_TRACE(threads);
    const Exec exec{false, threads};
    Seen loop, reduce, invoke;
    mm::for_range(exec, 0, 10000, 16, [&](int, int) { loop.record(); });
    const int64_t sum = mm::parallel_reduce(
        exec, tbb::blocked_range<int64_t>(0, 10000, 16), int64_t{0},
        [&](const tbb::blocked_range<int64_t>& r, int64_t s) {
          reduce.record();
          for (int64_t i = r.begin(); i < r.end(); ++i) s += i;
          return s;
        },
        [](int64_t a, int64_t b) { return a + b; });
    mm::parallel_invoke(exec, [&] { invoke.record(); }, [&] { invoke.record(); });
    EXPECT_EQ(sum, 10000 * 9999 / 2);
    for (const Seen* s : {&loop, &reduce, &invoke}) {
      EXPECT_EQ(s->concurrency, threads);
      EXPECT_LE(static_cast<int>(s->threads.size()), threads);
    }
  }
}

TEST(Exec, NestedStagesKeepTheOuterArena) {
  // A stage under exec calling a kernel under the same exec runs it in the stage's arena (no new one).
  const Exec exec{false, 3};
  int inner = 0;
  mm::with_threads(exec, [&] {
    mm::for_range(exec, 0, 1, 1, [&](int, int) { inner = tbb::this_task_arena::max_concurrency(); });
  });
  EXPECT_EQ(inner, 3);
}

TEST(Exec, SerialPathRunsOnTheCallingThreadAndStartsNoParallelRegion) {
  const Exec serial{true, 0};
  const int64_t before = parallel_regions().load();
  Seen seen;
  int calls = 0;
  mm::for_range(serial, 0, 100000, 16, [&](int lo, int hi) {
    ++calls;
    EXPECT_EQ(lo, 0);
    EXPECT_EQ(hi, 100000);
    seen.record();
  });
  mm::parallel_invoke(serial, [&] { seen.record(); }, [&] { seen.record(); });
  int stage = 0;
  mm::with_threads(serial, [&] { stage = tbb::this_task_arena::max_concurrency(); });
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(seen.threads.size(), 1u);
  EXPECT_EQ(*seen.threads.begin(), std::this_thread::get_id());
  EXPECT_EQ(stage, 1);  // a stage on the serial path runs in a one-slot arena (Embree's builds stay serial)
  EXPECT_EQ(parallel_regions().load(), before);
  mm::for_range(Exec{false, 2}, 0, 100, 1, [](int, int) {});  // the count can tell
  EXPECT_GT(parallel_regions().load(), before);
}

TEST(Exec, ChunkedReductionGivesTheSameBitsOnBothPaths) {
  // A floating-point sum: the serial path reduces the same chunks in the same order.
  std::vector<double> x(50000);
  for (size_t i = 0; i < x.size(); ++i) x[i] = 1.0 / (1.0 + static_cast<double>(i) * 0.37);
  auto run = [&](const Exec& exec) {
    return mm::parallel_reduce(
        exec, tbb::blocked_range<size_t>(0, x.size(), 1000), 0.0,
        [&](const tbb::blocked_range<size_t>& r, double s) {
          for (size_t i = r.begin(); i < r.end(); ++i) s += x[i];
          return s;
        },
        [](double a, double b) { return a + b; });
  };
  const double serial = run(Exec{true, 0});
  for (int threads : {1, 2, 4}) EXPECT_EQ(run(Exec{false, threads}), serial) << threads;
}

TEST(Exec, ParallelSortGivesStdSortsOrderForEveryLengthAndThreadCount) {
  // Lengths around the chunk size (one chunk, a partial last chunk, an odd number of runs to merge), values
  // with repeats (the order of equal pairs cannot show) from a fixed pseudo-random sequence.
  const size_t grain = 64;
  uint64_t state = 12345;
  for (size_t n : {size_t(0), size_t(1), grain, grain + 1, 3 * grain + 7, 16 * grain, 37 * grain + 5}) {
    std::vector<std::pair<int32_t, int32_t>> v(n);
    for (auto& p : v) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      p = {static_cast<int32_t>(state >> 60), static_cast<int32_t>((state >> 33) % 1000)};
    }
    std::vector<std::pair<int32_t, int32_t>> want = v;
    std::sort(want.begin(), want.end());
    for (int threads : {1, 2, 4}) {
      std::vector<std::pair<int32_t, int32_t>> got = v;
      with_threads(Exec{false, threads}, [&] { mm::parallel_sort(got, grain); });
      EXPECT_EQ(got, want) << n << " elements, " << threads << " threads";
    }
  }
  std::vector<int> down = {5, 4, 3, 2, 1, 0};
  mm::parallel_sort(down, 2, std::greater<>());
  EXPECT_EQ(down, (std::vector<int>{5, 4, 3, 2, 1, 0}));
  mm::parallel_sort(down, 2);
  EXPECT_EQ(down, (std::vector<int>{0, 1, 2, 3, 4, 5}));
}
