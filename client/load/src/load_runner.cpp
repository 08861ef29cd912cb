#include "tessera/load/load_runner.h"

#include "tessera/dl/json.h"
#include "tessera/import/importer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

namespace tessera::load {
namespace {

using Clock = std::chrono::steady_clock;
using client::Connection;
using client::EncodedJob;
using client::JobResult;

/// Retry-after used when a Busy carries none, milliseconds.
constexpr uint32_t kDefaultRetryMs = 10;
/// Pause between attempts to reopen a lost connection, milliseconds.
constexpr uint32_t kReconnectPauseMs = 100;

double msBetween(Clock::time_point from, Clock::time_point to) {
    return std::chrono::duration<double, std::milli>(to - from).count();
}

/// What every worker shares: the encoded jobs and the counters, under one mutex.
class LoadState {
  public:
    LoadState(const LoadOptions& options, std::vector<EncodedJob> interactive,
              std::vector<EncodedJob> batch)
        : mOptions(options), mInteractive(std::move(interactive)), mBatch(std::move(batch)),
          mEnd(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(options.durationS))) {}

    const LoadOptions& options() const { return mOptions; }
    Clock::time_point end() const { return mEnd; }
    bool running() const { return Clock::now() < mEnd; }

    /// A random scene of a random class (by the mix).
    std::pair<EncodedJob, bool> pickJob(std::mt19937_64& random) const {
        const bool batch =
            std::uniform_real_distribution<double>(0, 1)(random) < mOptions.mix.batch;
        const auto& jobs = batch ? mBatch : mInteractive;
        return {jobs[std::uniform_int_distribution<size_t>(0, jobs.size() - 1)(random)], batch};
    }

    void countBusy() {
        std::lock_guard lock(mMutex);
        ++mReport.busy;
    }
    void countError() {
        std::lock_guard lock(mMutex);
        ++mReport.errors;
    }
    void countLost() {
        std::lock_guard lock(mMutex);
        ++mReport.errors, ++mReport.lost;
    }
    void recordOk(bool batch, double firstTileMs, double jobMs) {
        std::lock_guard lock(mMutex);
        ++mReport.jobs;
        ClassSamples& samples = batch ? mReport.batch : mReport.interactive;
        ++samples.jobs;
        samples.firstTileMs.push_back(firstTileMs);
        samples.jobMs.push_back(jobMs);
    }
    LoadReport takeReport() {
        std::lock_guard lock(mMutex);
        return std::move(mReport);
    }

  private:
    const LoadOptions& mOptions;
    std::vector<EncodedJob> mInteractive, mBatch;
    Clock::time_point mEnd;
    std::mutex mMutex;
    LoadReport mReport;
};

/// One job until it is answered for good: retries Busy after its hint while the run lasts.
/// Returns false when the connection failed (the caller reopens it).
/// Set when the server accepts the job (its first Progress): a connection that then closes
/// without the JobDone lost it; one that closes while draining before accepting refused it.
using AcceptedFlag = std::shared_ptr<std::atomic<bool>>;

client::JobHandlers watchAcceptance(const AcceptedFlag& accepted) {
    client::JobHandlers handlers;
    handlers.onAccepted = [accepted](uint32_t) { accepted->store(true); };
    return handlers;
}

bool runJob(LoadState& state, Connection& connection, std::optional<uint64_t> started,
            AcceptedFlag accepted, const EncodedJob& job, bool batch,
            Clock::time_point firstSubmit) {
    for (;;) {
        const Clock::time_point attempt = Clock::now();
        if (!started) accepted = std::make_shared<std::atomic<bool>>(false);
        auto id =
            started ? Result<uint64_t>(*started) : connection.start(job, watchAcceptance(accepted));
        started.reset();
        if (!id) {
            state.countError();
            return false;
        }
        auto result = connection.wait(*id);
        if (!result) {
            // Sent, but the connection ended before its JobDone. Closed while draining before
            // the server accepted it: a retryable refusal (it may not even have been read).
            // Anything else is a job lost.
            if (result.status().code() == ErrorCode::kUnavailable && !accepted->load())
                state.countError();
            else
                state.countLost();
            return false;
        }
        if (result->status.code() == ErrorCode::kBusy) {
            state.countBusy();
            if (!state.running()) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(
                result->retryAfterMs ? result->retryAfterMs : kDefaultRetryMs));
            continue;
        }
        if (!result->status.isOk()) {
            state.countError();
            return true;
        }
        const double offset = msBetween(firstSubmit, attempt);
        state.recordOk(batch, offset + result->firstTileMs, msBetween(firstSubmit, Clock::now()));
        return true;
    }
}

Result<std::unique_ptr<Connection>> open(const LoadOptions& options, uint32_t worker) {
    return Connection::connect(options.server,
                               {options.token, "tessera-load/" + std::to_string(worker)});
}

/// Reopens a lost connection, pausing between tries, until it works or the run ends.
std::unique_ptr<Connection> reopen(LoadState& state, uint32_t worker) {
    while (state.running()) {
        auto connection = open(state.options(), worker);
        if (connection) return std::move(connection).value();
        std::this_thread::sleep_for(std::chrono::milliseconds(kReconnectPauseMs));
    }
    return nullptr;
}

/// Closed loop: one job in flight, back to back.
void closedWorker(LoadState& state, std::unique_ptr<Connection> connection, uint32_t worker) {
    std::mt19937_64 random(0x7e55e7a + worker);
    while (state.running()) {
        if (!connection && !(connection = reopen(state, worker))) return;
        auto [job, batch] = state.pickJob(random);
        if (!runJob(state, *connection, std::nullopt, nullptr, job, batch, Clock::now()))
            connection.reset();
    }
}

/// A job submitted by an open-loop arrival, waiting for its collector.
struct InFlight {
    uint64_t id = 0;
    AcceptedFlag accepted;
    EncodedJob job;
    bool batch = false;
    Clock::time_point submitted;
};

/// The arrivals of one connection's share of an open loop, FIFO to its collector.
class ArrivalQueue {
  public:
    void push(InFlight job) {
        std::lock_guard lock(mMutex);
        mJobs.push_back(std::move(job));
        mReady.notify_one();
    }
    void close() {
        std::lock_guard lock(mMutex);
        mClosed = true;
        mReady.notify_one();
    }
    /// The oldest job; nullopt once closed and empty.
    std::optional<InFlight> pop() {
        std::unique_lock lock(mMutex);
        mReady.wait(lock, [&] { return mClosed || !mJobs.empty(); });
        if (mJobs.empty()) return std::nullopt;
        InFlight job = std::move(mJobs.front());
        mJobs.pop_front();
        return job;
    }

  private:
    std::mutex mMutex;
    std::condition_variable mReady;
    std::deque<InFlight> mJobs;
    bool mClosed = false;
};

/// Open loop, one connection's share: `perConnectionRate` jobs/s arriving whatever the server
/// does (Poisson: exponential gaps; fixed: even gaps, phase-shifted per connection so the
/// overall spacing is even too). Jobs are pipelined; a collector waits for them in order.
void openWorker(LoadState& state, Connection& connection, uint32_t worker) {
    const LoadOptions& o = state.options();
    const double perConnectionRate = o.rate / o.concurrency;
    std::mt19937_64 random(0x0be11007 + worker);
    std::exponential_distribution<double> gap(perConnectionRate);
    ArrivalQueue queue;
    std::thread collector([&] {
        while (auto job = queue.pop())
            (void)runJob(state, connection, job->id, job->accepted, job->job, job->batch,
                         job->submitted);
    });
    auto seconds = [](double s) {
        return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
    };
    Clock::time_point next = Clock::now() + seconds(double(worker) / o.rate);
    if (o.arrivals == Arrivals::kPoisson) next = Clock::now() + seconds(gap(random));
    while (next < state.end()) {
        std::this_thread::sleep_until(next);
        auto [job, batch] = state.pickJob(random);
        const Clock::time_point submitted = Clock::now();
        auto accepted = std::make_shared<std::atomic<bool>>(false);
        auto id = connection.start(job, watchAcceptance(accepted));
        if (id)
            queue.push({*id, accepted, job, batch, submitted});
        else
            state.countError();
        next += seconds(o.arrivals == Arrivals::kPoisson ? gap(random) : 1.0 / perConnectionRate);
    }
    queue.close();
    collector.join();
}

Result<std::vector<EncodedJob>> encodeAll(const LoadOptions& o,
                                          const std::vector<dl::DisplayList>& scenes,
                                          wire::PriorityClass priority) {
    wire::JobParams params;
    params.width = o.width;
    params.height = o.height;
    params.tileSize = o.tileSize;
    params.priority = priority;
    std::vector<EncodedJob> jobs;
    for (const dl::DisplayList& scene : scenes) {
        auto job = client::encodeJob(params, scene);
        if (!job) return job.status();
        jobs.push_back(std::move(job).value());
    }
    return jobs;
}

} // namespace

Result<LoadReport> runLoad(const LoadOptions& options, const std::vector<dl::DisplayList>& scenes) {
    if (scenes.empty()) return Status(ErrorCode::kInvalidArgument, "no scenes to submit");
    auto interactive = encodeAll(options, scenes, wire::PriorityClass::kInteractive);
    if (!interactive) return interactive.status();
    auto batch = encodeAll(options, scenes, wire::PriorityClass::kBatch);
    if (!batch) return batch.status();
    std::vector<std::unique_ptr<Connection>> connections;
    for (uint32_t i = 0; i < options.concurrency; ++i) {
        auto connection = open(options, i);
        if (!connection) return connection.status();
        connections.push_back(std::move(connection).value());
    }
    const Clock::time_point start = Clock::now();
    LoadState state(options, std::move(interactive).value(), std::move(batch).value());
    std::vector<std::thread> workers;
    for (uint32_t i = 0; i < options.concurrency; ++i) {
        if (options.rate > 0)
            workers.emplace_back([&, i] { openWorker(state, *connections[i], i); });
        else
            workers.emplace_back([&, i] { closedWorker(state, std::move(connections[i]), i); });
    }
    for (std::thread& worker : workers)
        worker.join();
    LoadReport report = state.takeReport();
    report.server = options.server;
    report.mode = options.rate > 0 ? "open" : "closed";
    report.concurrency = options.concurrency;
    report.durationS = msBetween(start, Clock::now()) / 1000.0;
    return report;
}

Result<dl::DisplayList> loadScene(const std::string& path) {
    std::string lower = path;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (lower.size() < 5 || lower.substr(lower.size() - 5) != ".json") {
        auto imported = import::importDocument(path);
        if (!imported) return imported.status();
        return std::move(imported->list);
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status(ErrorCode::kNotFound, "cannot open '" + path + "'");
    std::ostringstream text;
    text << in.rdbuf();
    auto list = dl::readJson(text.str());
    if (!list) return Status(list.status().code(), path + ": " + list.status().message());
    return list;
}

} // namespace tessera::load
