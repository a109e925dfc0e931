#include "trident/simulation/remote.hpp"

#include <algorithm>

namespace trident::simulation {

void RemoteChannel::play(const std::string& tool, std::shared_ptr<const Motion> motion) {
    std::lock_guard lock(mutex_);
    playing_[tool] = {std::move(motion), std::nullopt};
    ++plays_;
}

void RemoteChannel::clear(const std::string& tool) {
    std::lock_guard lock(mutex_);
    playing_.erase(tool);
}

void RemoteChannel::setBlocked(const std::string& camera, bool blocked) {
    std::lock_guard lock(mutex_);
    if (blocked) {
        blocked_.insert(camera);
    } else {
        blocked_.erase(camera);
    }
}

std::set<std::string> RemoteChannel::blocked() const {
    std::lock_guard lock(mutex_);
    return blocked_;
}

std::optional<Eigen::Isometry3d> RemoteChannel::poseAt(const std::string& tool, double t_s) {
    std::shared_ptr<const Motion> motion;
    double start = 0.0;
    {
        std::lock_guard lock(mutex_);
        const auto it = playing_.find(tool);
        if (it == playing_.end() || !it->second.motion) return std::nullopt;
        if (!it->second.start_s) it->second.start_s = t_s;
        it->second.last_s = std::max(it->second.last_s, t_s);
        motion = it->second.motion;
        start = *it->second.start_s;
    }
    return motion->poseAt(t_s - start);
}

std::uint64_t RemoteChannel::plays() const {
    std::lock_guard lock(mutex_);
    return plays_;
}

std::optional<double> RemoteChannel::playedSeconds(const std::string& tool) const {
    std::lock_guard lock(mutex_);
    const auto it = playing_.find(tool);
    if (it == playing_.end()) return std::nullopt;
    return it->second.start_s ? it->second.last_s - *it->second.start_s : 0.0;
}

void RemoteChannel::setFault(const std::string& message) {
    std::lock_guard lock(mutex_);
    if (message.empty()) {
        fault_.reset();
    } else {
        fault_ = message;
    }
}

std::optional<std::string> RemoteChannel::fault() const {
    std::lock_guard lock(mutex_);
    return fault_;
}

std::shared_ptr<RemoteChannel> remoteChannel(const std::string& name) {
    static std::mutex mutex;
    static std::map<std::string, std::weak_ptr<RemoteChannel>> channels;
    std::lock_guard lock(mutex);
    auto& slot = channels[name];
    auto channel = slot.lock();
    if (!channel) {
        channel = std::make_shared<RemoteChannel>();
        slot = channel;
    }
    return channel;
}

namespace {

class RemoteMotion final : public Motion {
public:
    RemoteMotion(std::shared_ptr<RemoteChannel> channel, std::string tool, const Eigen::Isometry3d& initial)
        : channel_(std::move(channel)), tool_(std::move(tool)), initial_(initial) {}
    Eigen::Isometry3d poseAt(double t_s) const override { return channel_->poseAt(tool_, t_s).value_or(initial_); }

private:
    std::shared_ptr<RemoteChannel> channel_;
    std::string tool_;
    Eigen::Isometry3d initial_;
};

}  // namespace

std::unique_ptr<Motion> makeRemote(std::shared_ptr<RemoteChannel> channel, std::string tool,
                                   const Eigen::Isometry3d& initial) {
    return std::make_unique<RemoteMotion>(std::move(channel), std::move(tool), initial);
}

}  // namespace trident::simulation
