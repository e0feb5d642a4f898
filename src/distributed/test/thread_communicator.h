// N ranks as N threads of one process, for tests: what the drivers do over
// MPI, checked under the sanitizers and without mpirun.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "distributed/communicator.h"

namespace hindsight::testing {

// The mailboxes of a group of ranks: box[to][from] holds messages in order.
class ThreadGroup {
 public:
  explicit ThreadGroup(int size) : size_(size), boxes_(static_cast<std::size_t>(size * size)) {}
  int size() const { return size_; }
  void Put(int from, int to, std::string bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    boxes_[static_cast<std::size_t>(to * size_ + from)].push_back(std::move(bytes));
    cv_.notify_all();
  }
  std::string Take(int from, int to) {
    std::unique_lock<std::mutex> lock(mutex_);
    auto& box = boxes_[static_cast<std::size_t>(to * size_ + from)];
    cv_.wait(lock, [&] { return !box.empty(); });
    std::string bytes = std::move(box.front());
    box.pop_front();
    return bytes;
  }

 private:
  int size_;
  std::vector<std::deque<std::string>> boxes_;
  std::mutex mutex_;
  std::condition_variable cv_;
};

class ThreadCommunicator final : public Communicator {
 public:
  ThreadCommunicator(ThreadGroup& group, int rank) : group_(group), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return group_.size(); }
  void Send(int to, std::string_view bytes) override { group_.Put(rank_, to, std::string(bytes)); }
  std::string Receive(int from) override { return group_.Take(from, rank_); }

 private:
  ThreadGroup& group_;
  int rank_;
};

// Runs body(comm) on `size` ranks, one thread each, and waits for them all.
inline void RunRanks(int size, const std::function<void(Communicator&)>& body) {
  ThreadGroup group(size);
  std::vector<std::thread> threads;
  for (int r = 0; r < size; ++r)
    threads.emplace_back([&, r] {
      ThreadCommunicator comm(group, r);
      body(comm);
    });
  for (auto& t : threads) t.join();
}

}  // namespace hindsight::testing
