// The thread count and progress line of fitting work started on one thread. The analysis sets
// them once for a scope (WorkScope), and every bootstrap, toy Monte Carlo and jackknife deep in
// its call chain uses them without each signature carrying them.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace roughgas::fitting {

// The default number of worker threads everywhere (simulation, bootstrap, toys, MPI ranks
// share it per node): one per core, at least 1.
int default_thread_count();

// Called with the step ("bootstrap", "toys"), items done and the most that may run; from the
// thread that opened the scope, at most every few hundred ms plus once at the end of a step.
using ProgressFn = std::function<void(std::string_view step, int done, int total)>;

// While alive, fitting calls made on this thread see `threads` (<= 0: one per core) and send
// progress to `progress` (may be empty). Scopes nest; the innermost wins.
class WorkScope {
 public:
  WorkScope(int threads, ProgressFn progress);
  ~WorkScope();
  WorkScope(const WorkScope&) = delete;
  WorkScope& operator=(const WorkScope&) = delete;

 private:
  const WorkScope* previous_;
  int threads_;
  ProgressFn progress_;
  friend int scope_threads();
  friend void report_progress(std::string_view, int, int, bool);
};

// The thread count of the innermost scope on this thread (1 outside any scope).
int scope_threads();
// Reports to the innermost scope's progress function; without `force` at most every 0.25 s.
void report_progress(std::string_view step, int done, int total, bool force = false);

// Runs fn(i) for i in [0, count) on `threads` threads (the calling thread is one of them); each
// i writes only its own slot, so results do not depend on the thread count. `on_main(done)` is
// called on the calling thread after each item it finished (for progress). An exception from
// fn is rethrown after all threads have stopped.
void parallel_for(std::size_t count, int threads, const std::function<void(std::size_t)>& fn,
                  const std::function<void(std::size_t done)>& on_main = {});

}  // namespace roughgas::fitting
