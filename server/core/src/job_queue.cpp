#include "tessera/server/job_queue.h"

#include "tessera/dl/assert.h"

#include <algorithm>

namespace tessera::server {
namespace {
const char* className(uint32_t index) { return index == 0 ? "interactive" : "batch"; }
} // namespace

Status validateQueueConfig(const JobQueueConfig& config) {
    for (uint32_t c = 0; c < wire::kPriorityClassCount; ++c) {
        if (config.classes[c].weight == 0)
            return {ErrorCode::kInvalidArgument,
                    std::string("queue weight of class ") + className(c) + " must be at least 1"};
        if (config.classes[c].maxQueuedJobs == 0)
            return {ErrorCode::kInvalidArgument, std::string("queue maxQueuedJobs of class ") +
                                                     className(c) + " must be at least 1"};
    }
    return Status::ok();
}

JobQueue::JobQueue(const JobQueueConfig& config) : mConfig(config) {
    TESSERA_CHECK(validateQueueConfig(config).isOk());
    mCredit = mConfig.classes[0].weight;
}

Status JobQueue::push(JobId job, wire::PriorityClass priority, uint32_t tileCount) {
    TESSERA_ASSERT(tileCount >= 1);
    const uint32_t c = uint32_t(priority);
    ClassQueue& queue = mClasses[c];
    if (queue.jobs.size() >= mConfig.classes[c].maxQueuedJobs)
        return {ErrorCode::kBusy, std::string("the ") + className(c) + " queue is full (" +
                                      std::to_string(queue.jobs.size()) + " jobs)"};
    queue.jobs.push_back({job, 0, tileCount});
    queue.tiles += tileCount;
    return Status::ok();
}

std::optional<TileTicket> JobQueue::next() {
    if (isEmpty()) return std::nullopt;
    // Deficit round robin with unit-cost tiles. A class found empty loses the rest of its
    // turn (DRR resets the deficit of an empty queue), so idle classes bank no credit.
    for (;;) {
        if (mCredit > 0 && !mClasses[mCurrent].jobs.empty()) {
            --mCredit;
            return take(mCurrent);
        }
        mCurrent = (mCurrent + 1) % wire::kPriorityClassCount;
        mCredit = mConfig.classes[mCurrent].weight;
    }
}

TileTicket JobQueue::take(uint32_t classIndex) {
    ClassQueue& queue = mClasses[classIndex];
    QueuedJob entry = queue.jobs.front();
    queue.jobs.pop_front();
    --queue.tiles;
    TileTicket ticket{entry.job, entry.nextTile, false, wire::PriorityClass(classIndex)};
    if (++entry.nextTile < entry.tileCount)
        queue.jobs.push_back(entry); // round robin among the class's jobs, tile by tile
    else
        ticket.lastOfJob = true;
    return ticket;
}

bool JobQueue::remove(JobId job) {
    for (ClassQueue& queue : mClasses) {
        auto it = std::find_if(queue.jobs.begin(), queue.jobs.end(),
                               [job](const QueuedJob& q) { return q.job == job; });
        if (it == queue.jobs.end()) continue;
        queue.tiles -= it->tileCount - it->nextTile;
        queue.jobs.erase(it);
        return true;
    }
    return false;
}

uint32_t JobQueue::queuedJobs(wire::PriorityClass priority) const {
    return uint32_t(mClasses[uint32_t(priority)].jobs.size());
}

uint64_t JobQueue::queuedTiles(wire::PriorityClass priority) const {
    return mClasses[uint32_t(priority)].tiles;
}

bool JobQueue::isEmpty() const {
    return std::all_of(mClasses.begin(), mClasses.end(),
                       [](const ClassQueue& q) { return q.jobs.empty(); });
}

} // namespace tessera::server
