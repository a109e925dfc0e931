// genicam_fake_camera: one Aravis fake GigE Vision camera (ArvGvFakeCamera) serving frames that
// Trident's image simulator renders for one camera of a scene (core/simulator/image_simulation). Frame n of
// the scene is the one whose time on the 1/rate grid of the wall clock matches the fake camera's
// frame timestamp, so that several such processes serve consistent triplets.
//
//   genicam_fake_camera --interface eth0 --serial TRIDENT-L --camera left --scene scene.json [--rate 30] [--cycle N]
//
// With --cycle N the scene's motion repeats every N frames: the N images are rendered once at start
// and served from memory, so that a loaded machine still serves every frame in time.
//
// It runs until SIGTERM or SIGINT. Test helper, not installed.
#include <arv.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>

#include "trident/image_simulation/scene.hpp"

namespace {

std::atomic<bool> g_stop{false};

void onSignal(int) { g_stop = true; }

struct Renderer {
    trident::image_simulation::Scene scene;
    std::optional<trident::image_simulation::ImageSimulator> simulator;
    std::string camera;
    double rate_hz = 30.0;
    std::uint64_t frames = 0;
    std::vector<std::vector<std::uint8_t>> cycle;  // pre-rendered frames, index modulo their count
};

void fill(ArvBuffer* buffer, void* data, guint32 /*exposure_us*/, guint32 /*gain*/, ArvPixelFormat format) {
    auto* r = static_cast<Renderer*>(data);
    if (!buffer) return;
    size_t size = 0;
    auto* out = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, &size)));
    // In the fill callback the buffer reports no received data yet; the fake camera has checked that
    // it holds width x height bytes (its payload) before calling.
    size = static_cast<size_t>(arv_buffer_get_image_width(buffer)) * static_cast<size_t>(arv_buffer_get_image_height(buffer));
    const double period_ns = 1e9 / r->rate_hz;
    const auto index = static_cast<std::uint64_t>(std::llround(static_cast<double>(arv_buffer_get_timestamp(buffer)) / period_ns));
    if (format != ARV_PIXEL_FORMAT_MONO_8) {
        static std::once_flag once;
        std::call_once(once, [&] { std::fprintf(stderr, "genicam_fake_camera: pixel format 0x%08x is not served (Mono8 only)\n", static_cast<unsigned>(format)); });
        std::memset(out, 0, size);
        return;
    }
    if (!r->cycle.empty()) {
        const auto& bytes = r->cycle[index % r->cycle.size()];
        std::memcpy(out, bytes.data(), std::min(size, bytes.size()));
    } else {
        const auto rendered = r->simulator->render(r->scene.placed(index), index, r->scene.faults);
        const auto& frame = rendered.frames.cameras.at(r->camera);
        if (!frame.image) {
            std::memset(out, 0, size);
            return;
        }
        std::memcpy(out, frame.image->bytes.data(), std::min(size, frame.image->bytes.size()));
    }
    ++r->frames;
}

}  // namespace

int main(int argc, char** argv) {
    std::string iface, serial, camera, scene_file;
    double rate = 30.0;
    int cycle = 0;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string k = argv[i], v = argv[i + 1];
        if (k == "--interface") iface = v;
        else if (k == "--serial") serial = v;
        else if (k == "--camera") camera = v;
        else if (k == "--scene") scene_file = v;
        else if (k == "--rate") rate = std::stod(v);
        else if (k == "--cycle") cycle = std::stoi(v);
        else {
            std::cerr << "genicam_fake_camera: unknown option " << k << "\n";
            return 2;
        }
    }
    if (iface.empty() || serial.empty() || camera.empty() || scene_file.empty() || !(rate > 0)) {
        std::cerr << "usage: genicam_fake_camera --interface IF --serial S --camera NAME --scene FILE [--rate HZ]\n";
        return 2;
    }
    Renderer r;
    try {
        r.scene = trident::image_simulation::loadScene(scene_file);
        const auto& cam = r.scene.rig.at(camera);
        trident::camera::CameraRig one;
        one.cameras.push_back(cam);  // render only this camera
        r.simulator.emplace(one, r.scene.image);
    } catch (const std::exception& e) {
        std::cerr << "genicam_fake_camera: " << e.what() << "\n";
        return 2;
    }
    r.camera = camera;
    r.rate_hz = rate;
    for (int n = 0; n < cycle; ++n) {
        auto rendered = r.simulator->render(r.scene.placed(static_cast<std::uint64_t>(n)), static_cast<std::uint64_t>(n), r.scene.faults);
        r.cycle.push_back(std::move(rendered.frames.cameras.at(camera).image->bytes));
    }
    const auto& intr = r.simulator->rig().cameras.front().intrinsics();

    std::signal(SIGTERM, onSignal);
    std::signal(SIGINT, onSignal);
    ArvGvFakeCamera* gv = arv_gv_fake_camera_new(iface.c_str(), serial.c_str());
    if (!gv || !arv_gv_fake_camera_is_running(gv)) {
        std::cerr << "genicam_fake_camera: cannot serve on interface " << iface << "\n";
        if (gv) g_object_unref(gv);
        return 1;
    }
    ArvFakeCamera* fake = arv_gv_fake_camera_get_fake_camera(gv);
    arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_WIDTH, static_cast<guint32>(intr.width));
    arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_HEIGHT, static_cast<guint32>(intr.height));
    arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_ACQUISITION_FRAME_PERIOD_US,
                                   static_cast<guint32>(std::llround(1e6 / rate)));
    arv_fake_camera_set_trigger_frequency(fake, rate);  // the "external" trigger of TriggerMode On
    arv_fake_camera_set_fill_pattern(fake, fill, &r);
    std::printf("genicam_fake_camera: %s serving camera '%s' (%dx%d) on %s at %.1f Hz\n", serial.c_str(), camera.c_str(),
                intr.width, intr.height, iface.c_str(), rate);
    std::fflush(stdout);
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    g_object_unref(gv);
    std::printf("genicam_fake_camera: %s stopped after %llu frames\n", serial.c_str(), static_cast<unsigned long long>(r.frames));
    return 0;
}
