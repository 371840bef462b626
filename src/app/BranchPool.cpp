// The branch jobs in a local pool of processes: which goes first, their command lines, failures.
#include "app/BranchPool.hpp"
#include "app/StopRequest.hpp"

#include <algorithm>
#include <csignal>
#include <deque>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <omp.h>

#include "app/BranchJobs.hpp"
#include "app/ProcessPool.hpp"
#include "app/SweepTable.hpp"

namespace fs = std::filesystem;

namespace chute {

namespace {
// The jobs to run, the last angle first: the stiff point (the longest job, dt ten times smaller)
// starts from its end state as soon as it is done, if it flowed steadily.
class BranchQueue {
public:
  BranchQueue(const fs::path& root, const RunConfig& cfg) : root_(root), cfg_(cfg) {
    const Job last = lastJob(cfg);
    std::vector<Job> order = {last};
    for (const Job& j : flowingJobs(cfg))
      if (j.index != last.index)
        order.push_back(j);
    for (const Job& j : order)
      if (statusOf(root, j).status != Status::Done)
        jobs_.push_back(j);
    queueStiffIfDue();
  }
  bool empty() const { return jobs_.empty(); }
  std::size_t size() const { return jobs_.size(); }
  Job pop() {
    const Job j = jobs_.front();
    jobs_.pop_front();
    return j;
  }
  // Once its source is known (after each branch), the stiff point goes first.
  void queueStiffIfDue() {
    if (!cfg_.stiffPoint || stiffQueued_)
      return;
    const StiffPlan plan = planStiffPoint(root_, cfg_);
    if (plan.state == StiffPlan::Ready && statusOf(root_, plan.job).status != Status::Done) {
      jobs_.push_front(plan.job);
      stiffQueued_ = true;
    }
  }

private:
  fs::path root_;
  const RunConfig& cfg_;
  std::deque<Job> jobs_;
  bool stiffQueued_ = false;
};

fs::path logOf(const fs::path& root, const Job& j) {
  return root / kBranchLogs /
         (angleFolderName(j.theta, j.kind == Kind::Stiff ? "stiff" : "branch") + ".log");
}

// The command line of a job: chute resume of its folder if it was started, else chute branch.
std::vector<std::string> commandOf(const fs::path& root, const Job& j, const JobStatus& st,
                                   const RunOptions& opt) {
  std::vector<std::string> args;
  if (st.status == Status::Running)
    args = {"resume", st.folder.string()};
  else if (j.kind == Kind::Stiff)
    args = {"branch", root.string(), "--stiff"};
  else
    args = {"branch", root.string(), "--angle", fmt::format("{}", j.theta)};
  args.push_back("--quiet");
  if (!opt.plots)
    args.push_back("--no-plots");
  return args;
}

// "24 deg (exit code 1: what it said last)".
std::string failureOf(const fs::path& root, const Job& j, const ChildExit& ended) {
  std::string msg = lastLine(logOf(root, j));
  if (msg.rfind("chute: error: ", 0) == 0)
    msg = msg.substr(14);
  return fmt::format("{} ({}{}{})", label(j), ended.reason(), msg.empty() ? "" : ": ", msg);
}
} // namespace

void runBranchesLocally(const fs::path& root, const SavedSettings& src, int jobs,
                        const RunOptions& opt) {
  const int threads = std::max(1, omp_get_max_threads() / jobs);
  BranchQueue queue(root, src.cfg);
  fs::create_directories(root / kBranchLogs);
  ProcessPool<Job> pool("a branch process", "the branches");
  std::vector<std::string> failures;
  int finished = 0;
  // A stop request (SIGTERM, SIGINT) goes on to every branch once; each writes its checkpoint
  // and exits with kExitStopped, and no new branch starts.
  bool forwarded = false;
  const auto passOnStop = [&] {
    if (stopRequested() && !forwarded) {
      pool.signalAll(SIGTERM);
      forwarded = true;
    }
  };
  while ((!queue.empty() && !stopRequested()) || pool.running() > 0) {
    while (static_cast<int>(pool.running()) < jobs && !queue.empty() && !stopRequested()) {
      const Job j = queue.pop();
      const JobStatus st = restartIfUnstarted(statusOf(root, j));
      pool.start(commandOf(root, j, st, opt), logOf(root, j), threads, j);
      if (!opt.quiet)
        std::cerr << fmt::format("chute: {} the {} branch ({} threads, log {})\n",
                                 st.status == Status::Running ? "continuing" : "started", label(j),
                                 threads, logOf(root, j).string());
    }
    passOnStop(); // a signal that came while a branch was starting
    const auto [j, ended] = pool.waitAny(passOnStop);
    if (ended.exitCode() == kExitStopped && stopRequested()) {
      if (!opt.quiet)
        std::cerr << fmt::format("chute: the {} branch stopped at its checkpoint\n", label(j));
    } else if (ended.succeeded()) {
      ++finished;
      if (!opt.quiet)
        std::cerr << fmt::format("chute: the {} branch is done ({} finished, {} running, {} "
                                 "waiting)\n",
                                 label(j), finished, pool.running(), queue.size());
      if (j.kind == Kind::Sweep)
        queue.queueStiffIfDue();
    } else {
      failures.push_back(failureOf(root, j, ended));
    }
  }
  if (stopRequested() && failures.empty())
    throw StopRequested(fmt::format("the branches wrote their checkpoints; continue with chute "
                                    "resume {}",
                                    root.string()));
  if (!failures.empty()) {
    std::string all;
    for (const auto& f : failures)
      all += (all.empty() ? "" : "; ") + f;
    throw std::runtime_error(fmt::format("{} branch{} failed: {}; logs in {}", failures.size(),
                                         failures.size() > 1 ? "es" : "", all,
                                         (root / kBranchLogs).string()));
  }
}

} // namespace chute
