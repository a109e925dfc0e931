// openigtlink_server: the live tracking stream as OpenIGTLink (core/platform/igt Server) for 3D Slicer and
// other IGT software. A tracking sink.
#include <algorithm>
#include <optional>

#include "trident/config/json_reader.hpp"
#include "trident/igt/server.hpp"
#include "trident/igt/tracking_sequence.hpp"
#include "trident/sdk/sdk.hpp"

namespace {

class OpenIgtLinkServerSink final : public trident::TrackingSink {
public:
    void configure(const trident::PluginConfig& config, const std::vector<trident::ToolDefinition>& tools) override {
        const auto json = trident::config::parseJson(config.params_json, config.where());
        const trident::config::JsonReader root(json, config.source, config.pointer);
        root.expectObject({"port", "address", "interface", "protocol", "reference", "tracker_name", "transforms",
                           "tdata", "status", "send_invalid", "queue_frames", "send_buffer_bytes", "max_clients"});
        trident::igt::ServerOptions o;
        o.port = static_cast<std::uint16_t>(root.optionalInteger("port", 18944, 0, 65535));
        o.address = root.optionalString("address").value_or("127.0.0.1");
        o.interface_name = root.optionalString("interface").value_or("");
        if (root.has("address") && root.has("interface")) root.fail("interface", "give either address or interface, not both");
        const auto protocol = root.optionalInteger("protocol", 3, 2, 3);
        o.header_version = protocol == 3 ? 2 : 1;
        o.reference_tool = root.optionalString("reference").value_or("");
        o.tracker_name = root.optionalString("tracker_name").value_or(trident::igt::kTrackerName);
        o.send_transforms = root.optionalBool("transforms", true);
        o.send_tdata = root.optionalBool("tdata", true);
        o.send_status = root.optionalBool("status", true);
        o.send_invalid = root.optionalBool("send_invalid", false);
        o.queue_frames = static_cast<std::size_t>(root.optionalInteger("queue_frames", 128, 1, 100000));
        o.send_buffer_bytes = static_cast<int>(root.optionalInteger("send_buffer_bytes", 0, 0, 64 << 20));
        o.max_clients = static_cast<std::size_t>(root.optionalInteger("max_clients", 16, 1, 1024));
        if (!o.send_transforms && !o.send_tdata) root.fail("tdata", "transforms and tdata are both off: nothing to stream");
        std::vector<std::string> names;
        for (const auto& t : tools) names.push_back(t.name);
        if (!o.reference_tool.empty() && std::find(names.begin(), names.end(), o.reference_tool) == names.end()) {
            std::string list;
            for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
            root.fail("reference", "'" + o.reference_tool + "' is not a tool of the site (tools: " +
                                       (list.empty() ? std::string("none") : list) + ")");
        }
        if (o.tracker_name.empty() || o.tracker_name.size() > trident::igt::kMaxDeviceName) {
            root.fail("tracker_name", "expected 1 to 20 characters (an OpenIGTLink device name), got '" + o.tracker_name + "'");
        }
        if (o.address.empty()) root.fail("address", "expected an IPv4 address such as 127.0.0.1 or 0.0.0.0");
        try {
            server_.emplace(o, names);
        } catch (const std::invalid_argument& e) {
            root.failHere(e.what());
        }
    }

    void start() override {
        if (!server_) throw std::runtime_error("openigtlink_server: start() before configure()");
        server_->start();
    }
    void stop() override {
        if (server_) server_->stop();
    }
    void consume(const trident::TrackingFrame& frame) override {
        if (!server_) return;
        try {
            server_->publish(frame);
        } catch (const std::exception&) {
            ++errors_;
        }
    }
    std::string statusLine() const override {
        if (!server_) return {};
        std::string s = server_->running() ? server_->statusLine() : "OpenIGTLink stopped";
        if (errors_ > 0) s += ", " + std::to_string(errors_) + " frames not encoded";
        return s;
    }

private:
    std::optional<trident::igt::Server> server_;
    std::uint64_t errors_ = 0;
};

trident::PluginDescriptor describe() {
    trident::PluginDescriptor d;
    d.manifest = {"openigtlink_server", "0.1.0",
                  "Streams tool poses over OpenIGTLink (TRANSFORM, TDATA, STATUS; v3 metadata) to 3D Slicer"};
    d.factories.tracking_sink = trident::makeFactory<trident::TrackingSink, OpenIgtLinkServerSink>();
    return d;
}

}  // namespace

TRIDENT_PLUGIN(describe)
