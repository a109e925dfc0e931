#pragma once
// The event bus: status changes and alarms, delivered synchronously to every subscriber.
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "trident/sdk/time.hpp"

namespace trident::kernel {

enum class Severity { Info, Warning, Alarm };

struct Event {
    std::string type;    // "tool_status", "camera_status", "plugin", "alarm", ...
    std::string source;  // tool, camera or plugin name
    Severity severity = Severity::Info;
    std::string message;
    Timestamp timestamp;
};

class EventBus {
public:
    using Handler = std::function<void(const Event&)>;
    // Returns an id for unsubscribe().
    int subscribe(Handler handler);
    void unsubscribe(int id);
    void publish(const Event& event);

private:
    std::mutex mutex_;
    int next_id_ = 1;
    std::vector<std::pair<int, Handler>> handlers_;
};

const char* toString(Severity s);

}  // namespace trident::kernel
