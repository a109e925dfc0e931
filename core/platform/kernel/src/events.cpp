#include "trident/kernel/events.hpp"

#include <algorithm>

namespace trident::kernel {

int EventBus::subscribe(Handler handler) {
    std::lock_guard lock(mutex_);
    handlers_.emplace_back(next_id_, std::move(handler));
    return next_id_++;
}

void EventBus::unsubscribe(int id) {
    std::lock_guard lock(mutex_);
    std::erase_if(handlers_, [id](const auto& h) { return h.first == id; });
}

void EventBus::publish(const Event& event) {
    std::vector<Handler> copy;
    {
        std::lock_guard lock(mutex_);
        for (const auto& h : handlers_) copy.push_back(h.second);
    }
    for (const auto& h : copy) h(event);  // outside the lock: a handler may subscribe or publish
}

const char* toString(Severity s) {
    switch (s) {
        case Severity::Info: return "info";
        case Severity::Warning: return "warning";
        case Severity::Alarm: return "alarm";
    }
    return "unknown";
}

}  // namespace trident::kernel
