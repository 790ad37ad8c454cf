#include "fitting/work_context.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace roughgas::fitting {
namespace {

thread_local const WorkScope* t_scope = nullptr;
thread_local std::chrono::steady_clock::time_point t_last{};

}  // namespace

int default_thread_count() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

WorkScope::WorkScope(int threads, ProgressFn progress)
    : previous_(t_scope),
      threads_(threads > 0 ? threads : default_thread_count()),
      progress_(std::move(progress)) {
  t_scope = this;
}

WorkScope::~WorkScope() {
  t_scope = previous_;
}

int scope_threads() {
  return t_scope ? t_scope->threads_ : 1;
}

void report_progress(std::string_view step, int done, int total, bool force) {
  if (!t_scope || !t_scope->progress_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - t_last < std::chrono::milliseconds(250)) return;
  t_last = now;
  t_scope->progress_(step, done, total);
}

void parallel_for(std::size_t count, int threads, const std::function<void(std::size_t)>& fn,
                  const std::function<void(std::size_t done)>& on_main) {
  const std::size_t n_threads =
      std::min<std::size_t>(count, static_cast<std::size_t>(std::max(threads, 1)));
  std::atomic<std::size_t> next{0}, done{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&](bool main) {
    for (std::size_t i; (i = next.fetch_add(1)) < count;) {
      try {
        fn(i);
      } catch (...) {
        const std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(count);
      }
      const std::size_t d = done.fetch_add(1) + 1;
      if (main && on_main) on_main(d);
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(n_threads > 0 ? n_threads - 1 : 0);
  for (std::size_t w = 1; w < n_threads; ++w) pool.emplace_back(work, false);
  work(true);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace roughgas::fitting
