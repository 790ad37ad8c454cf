#include "ensemble/scheduler.hpp"

#include <algorithm>
#include <exception>
#include <string>

namespace roughgas {

ReplicaScheduler::ReplicaScheduler(int threads) {
  const int n = std::max(1, threads);
  pool_.reserve(n);
  for (int i = 0; i < n; ++i) pool_.emplace_back([this] { thread_main(); });
}

ReplicaScheduler::~ReplicaScheduler() {
  {
    std::lock_guard lock(mu_);
    cancelled_ = paused_ = shutdown_ = true;
    stop_ = true;
  }
  work_cv_.notify_all();
  pool_.clear();  // joins
}

void ReplicaScheduler::thread_main() {
  for (;;) {
    Task task;
    {
      std::unique_lock lock(mu_);
      work_cv_.wait(
          lock, [&] { return shutdown_ || (!paused_ && (!parked_.empty() || !fresh_.empty())); });
      if (shutdown_) return;
      if (!parked_.empty()) {
        auto it = parked_.begin();
        task = std::move(it->second);
        parked_.erase(it);
      } else {
        task = std::move(fresh_.front());
        fresh_.pop_front();
      }
      running_.emplace(key(task.job), Running{task.job, task.collisions.get()});
    }
    std::optional<ReplicaResult> result;
    bool unstarted = false;  // stopped while preparing its initial state
    try {
      if (!task.run) {
        const auto n = static_cast<std::uint64_t>(task.job.scene->model.N);
        preparing_ += n;
        struct Done {
          std::atomic<std::uint64_t>& a;
          std::uint64_t n;
          ~Done() { a -= n; }
        } done{preparing_, n};
        task.run.emplace(*task.job.scene, task.job.index, &stop_);
      }
      if (task.run->run(&stop_, task.collisions.get())) result = std::move(task.run->result());
    } catch (const engine::Stopped&) {
      unstarted = true;
    } catch (const std::exception& e) {
      result.emplace();
      result->index = task.job.index;
      result->status = std::string("failed: ") + e.what();
    } catch (...) {
      result.emplace();
      result->index = task.job.index;
      result->status = "failed: unknown exception";
    }
    {
      std::lock_guard lock(mu_);
      running_.erase(key(task.job));
      if (result) {
        finished_collisions_ += task.collisions->load(std::memory_order_relaxed);
        finished_.push_back({task.job.job, std::move(*result)});
      } else if (unstarted && !cancelled_) {
        // Back among the fresh ones, in order: a checkpoint lists those never started as the
        // queue from its first index on.
        const auto at = std::find_if(fresh_.begin(), fresh_.end(),
                                     [&](const Task& t) { return key(task.job) < key(t.job); });
        fresh_.insert(at, std::move(task));
      } else if (!cancelled_) {
        const auto k = key(task.job);
        parked_.emplace(k, std::move(task));
      }
    }
    done_cv_.notify_all();
  }
}

void ReplicaScheduler::submit(const ReplicaJob& job) {
  {
    std::lock_guard lock(mu_);
    if (cancelled_) return;
    Task t;
    t.job = job;
    fresh_.push_back(std::move(t));
  }
  work_cv_.notify_one();
}

void ReplicaScheduler::submit(const ReplicaJob& job, ReplicaRun paused) {
  {
    std::lock_guard lock(mu_);
    if (cancelled_) return;
    Task t;
    t.job = job;
    t.run.emplace(std::move(paused));
    parked_.emplace(key(job), std::move(t));
  }
  work_cv_.notify_one();
}

void ReplicaScheduler::pause() {
  std::lock_guard lock(mu_);
  paused_ = true;
  stop_ = true;
}

void ReplicaScheduler::wait_stopped() {
  std::unique_lock lock(mu_);
  done_cv_.wait(lock, [&] { return running_.empty(); });
}

void ReplicaScheduler::resume() {
  {
    std::lock_guard lock(mu_);
    if (cancelled_) return;
    paused_ = false;
    stop_ = false;
  }
  work_cv_.notify_all();
}

void ReplicaScheduler::cancel() {
  std::lock_guard lock(mu_);
  paused_ = cancelled_ = true;
  stop_ = true;
  fresh_.clear();
  parked_.clear();
}

std::vector<FinishedReplica> ReplicaScheduler::collect(std::chrono::milliseconds wait) {
  std::unique_lock lock(mu_);
  if (finished_.empty() && wait.count() > 0)
    done_cv_.wait_for(lock, wait, [&] { return !finished_.empty(); });
  std::vector<FinishedReplica> out;
  out.swap(finished_);
  return out;
}

int ReplicaScheduler::running() const {
  std::lock_guard lock(mu_);
  return static_cast<int>(running_.size());
}

int ReplicaScheduler::pending() const {
  std::lock_guard lock(mu_);
  return static_cast<int>(fresh_.size() + parked_.size() + running_.size());
}

std::vector<ReplicaJob> ReplicaScheduler::unfinished() const {
  std::lock_guard lock(mu_);
  std::vector<ReplicaJob> out;
  for (const auto& t : fresh_) out.push_back(t.job);
  for (const auto& [k, t] : parked_) out.push_back(t.job);
  for (const auto& [k, r] : running_) out.push_back(r.job);
  std::sort(out.begin(), out.end(),
            [](const ReplicaJob& a, const ReplicaJob& b) { return key(a) < key(b); });
  return out;
}

std::uint64_t ReplicaScheduler::collisions() const {
  std::lock_guard lock(mu_);
  std::uint64_t c = finished_collisions_;
  for (const auto& [k, r] : running_) c += r.collisions->load(std::memory_order_relaxed);
  for (const auto& [k, t] : parked_) c += t.collisions->load(std::memory_order_relaxed);
  return c;
}

std::vector<std::pair<ReplicaJob, const ReplicaRun*>> ReplicaScheduler::parked() const {
  std::lock_guard lock(mu_);
  std::vector<std::pair<ReplicaJob, const ReplicaRun*>> out;
  for (const auto& [k, t] : parked_) out.emplace_back(t.job, &*t.run);
  return out;
}

std::vector<ReplicaJob> ReplicaScheduler::queued() const {
  std::lock_guard lock(mu_);
  std::vector<ReplicaJob> out;
  for (const auto& t : fresh_) out.push_back(t.job);
  return out;
}

}  // namespace roughgas
