// The GenICam triplet assembler, clock mapping, pixel conversion and settings, with synthetic
// timestamps (no Aravis, no cameras).
#include <gtest/gtest.h>

#include "trident/genicam/pixels.hpp"
#include "trident/genicam/settings.hpp"
#include "trident/genicam/triplet_assembler.hpp"

using namespace trident;
using namespace trident::genicam;
using namespace std::chrono_literals;

namespace {

const SteadyClock::time_point T0 = SteadyClock::time_point(std::chrono::seconds(1000));
constexpr double kPeriodMs = 1000.0 / 30.0;

double msBetween(SteadyClock::time_point a, SteadyClock::time_point b) {
    return std::chrono::duration<double, std::milli>(a - b).count();
}

SteadyClock::time_point at(double ms) {
    return T0 + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double, std::milli>(ms));
}

AssemblerSettings threeCameras() {
    AssemblerSettings s;
    s.cameras = {"left", "middle", "right"};
    s.rate_hz = 30.0;
    s.tolerance_ms = 2.0;
    s.max_wait_ms = 50.0;
    s.min_cameras = 2;
    s.queue_capacity = 16;
    return s;
}

Image tiny(std::uint8_t value) {
    Image img;
    img.width = 2;
    img.height = 1;
    img.bytes = {value, value};
    return img;
}

// Frame of camera `cam` for trigger `n`: exposure at n periods + skew, received 5 ms later.
IncomingFrame frame(std::size_t cam, std::uint64_t id, int n, double skew_ms = 0.0) {
    const auto t = at(n * kPeriodMs + skew_ms);
    return {cam, id, t, t + 5ms, tiny(static_cast<std::uint8_t>(n))};
}

}  // namespace

TEST(TripletAssembler, GroupsSynchronisedFramesIntoCompleteTripletsWithConsecutiveIndices) {
    TripletAssembler a(threeCameras());
    const double skews[3] = {-0.7, 0.0, 0.9};  // within the 2 ms tolerance
    for (int n = 0; n < 10; ++n) {
        for (std::size_t c = 0; c < 3; ++c) a.push(frame(c, 100 * c + n, n, skews[c] * ((n % 2) ? 1 : -1)));
    }
    // A set closes the moment its last camera arrives: no waiting, nothing left open.
    ASSERT_EQ(a.ready(), 10u);
    EXPECT_EQ(a.open(), 0u);
    for (int n = 0; n < 10; ++n) {
        auto set = a.pop();
        ASSERT_TRUE(set);
        EXPECT_EQ(set->trigger_index, static_cast<std::uint64_t>(n));
        ASSERT_EQ(set->cameras.size(), 3u);
        for (const auto& [name, f] : set->cameras) {
            EXPECT_EQ(f.status, CameraStatus::OK) << name;
            EXPECT_EQ(f.trigger_index, static_cast<std::uint64_t>(n));
            ASSERT_TRUE(f.image);
            EXPECT_EQ(f.image->bytes[0], n) << "frames of trigger " << n << " stay together";
        }
    }
    const auto& c = a.counters();
    EXPECT_EQ(c.sets_complete, 10u);
    EXPECT_EQ(c.sets_incomplete + c.sets_dropped + c.sets_overflowed, 0u);
    for (const auto& cam : c.cameras) {
        EXPECT_EQ(cam.received, 10u);
        EXPECT_EQ(cam.delivered, 10u);
        EXPECT_EQ(cam.missed + cam.discarded + cam.id_resyncs, 0u);
    }
    // Skew against the median: left and right are 0.7 and 0.9 ms off, middle is the median.
    EXPECT_NEAR(c.cameras[0].skew_ms_max, 0.7, 1e-6);
    EXPECT_NEAR(c.cameras[2].skew_ms_max, 0.9, 1e-6);
    EXPECT_NEAR(c.cameras[1].skew_ms_max, 0.0, 1e-6);
}

TEST(TripletAssembler, FramesArrivingInAnyInterleavingAreGroupedTheSame) {
    TripletAssembler a(threeCameras());
    // The right camera runs two frames ahead of the others.
    a.push(frame(2, 0, 0));
    a.push(frame(2, 1, 1));
    a.push(frame(0, 0, 0));
    a.push(frame(1, 0, 0));
    ASSERT_EQ(a.ready(), 1u);
    a.push(frame(1, 1, 1));
    a.push(frame(0, 1, 1));
    a.poll(at(kPeriodMs + 60));
    ASSERT_EQ(a.ready(), 2u);
    for (int n = 0; n < 2; ++n) {
        const auto set = a.pop();
        for (const auto& [name, f] : set->cameras) {
            ASSERT_TRUE(f.image) << name;
            EXPECT_EQ(f.image->bytes[0], n);
        }
    }
    EXPECT_EQ(a.counters().sets_complete, 2u);
}

TEST(TripletAssembler, ADroppedFrameGivesThatCameraMissingAsSoonAsItDeliversTheNextOne) {
    TripletAssembler a(threeCameras());
    for (std::size_t c = 0; c < 3; ++c) a.push(frame(c, 10, 0));
    a.push(frame(0, 11, 1));
    a.push(frame(1, 11, 1));  // right drops trigger 1
    EXPECT_EQ(a.ready(), 1u) << "set 1 still waits for the right camera";
    a.push(frame(2, 12, 2));  // right delivers trigger 2: set 1 can be closed at once, without waiting
    ASSERT_EQ(a.ready(), 2u);
    a.pop();
    const auto set = a.pop();
    EXPECT_EQ(set->trigger_index, 1u);
    EXPECT_EQ(set->cameras.at("left").status, CameraStatus::OK);
    EXPECT_EQ(set->cameras.at("middle").status, CameraStatus::OK);
    const auto& right = set->cameras.at("right");
    EXPECT_EQ(right.status, CameraStatus::MISSING);
    EXPECT_FALSE(right.image);
    EXPECT_NE(right.error.find("no frame for trigger 1"), std::string::npos) << right.error;
    EXPECT_EQ(right.trigger_index, 1u);
    const auto& c = a.counters();
    EXPECT_EQ(c.sets_complete, 1u);
    EXPECT_EQ(c.sets_incomplete, 1u);
    EXPECT_EQ(c.cameras[2].missed, 1u);
    EXPECT_EQ(c.cameras[0].missed + c.cameras[1].missed, 0u);
    EXPECT_EQ(c.cameras[2].id_resyncs, 0u) << "the right camera's id still follows the triggers";
}

TEST(TripletAssembler, ASilentCameraIsWaitedForOnlyUntilMaxWait) {
    TripletAssembler a(threeCameras());
    a.push(frame(0, 0, 0));
    a.push(frame(1, 0, 0));
    const auto first_arrival = at(5.0);
    ASSERT_TRUE(a.nextDeadline());
    EXPECT_EQ(*a.nextDeadline(), first_arrival + 50ms);
    a.poll(first_arrival + 49ms);
    EXPECT_EQ(a.ready(), 0u);
    a.poll(first_arrival + 50ms);
    ASSERT_EQ(a.ready(), 1u);
    const auto set = a.pop();
    EXPECT_EQ(set->cameras.at("right").status, CameraStatus::MISSING);
    EXPECT_EQ(a.counters().sets_incomplete, 1u);
    EXPECT_FALSE(a.nextDeadline());
}

TEST(TripletAssembler, AnOfflineCameraIsNotWaitedForAndSaysWhy) {
    TripletAssembler a(threeCameras());
    a.setOnline(2, false, "control of the camera lost");
    EXPECT_EQ(a.onlineCount(), 2u);
    a.push(frame(0, 0, 0));
    a.push(frame(1, 0, 0));
    ASSERT_EQ(a.ready(), 1u) << "closed without waiting";
    const auto set = a.pop();
    const auto& right = set->cameras.at("right");
    EXPECT_EQ(right.status, CameraStatus::MISSING);
    EXPECT_EQ(right.error, "camera offline: control of the camera lost");
    EXPECT_EQ(a.counters().cameras[2].missed, 0u) << "an offline camera misses nothing";

    // Going offline closes a set that waited only for that camera.
    a.push(frame(0, 1, 1));
    a.push(frame(2, 5, 1));  // (a frame still in flight from before)
    EXPECT_EQ(a.ready(), 0u);
    a.setOnline(1, false, "unplugged");
    EXPECT_EQ(a.ready(), 1u);
}

TEST(TripletAssembler, FramesOutsideTheToleranceAreNotGroupedAndTooSmallSetsAreDropped) {
    TripletAssembler a(threeCameras());
    a.push(frame(0, 0, 0));
    a.push(frame(1, 0, 0, 0.5));
    a.push(frame(2, 0, 0, 6.0));  // 6 ms late: beyond the 2 ms tolerance, and past set 0
    ASSERT_EQ(a.ready(), 1u);
    EXPECT_EQ(a.pop()->cameras.at("right").status, CameraStatus::MISSING);
    // The right frame alone forms a set; it closes when the others move past it, and is dropped.
    a.push(frame(0, 1, 1));
    a.push(frame(1, 1, 1));
    a.push(frame(2, 1, 1));
    const auto& c = a.counters();
    EXPECT_EQ(c.sets_dropped, 1u);
    EXPECT_EQ(c.cameras[2].discarded, 1u);
    EXPECT_EQ(c.cameras[0].missed, 1u);
    EXPECT_EQ(c.cameras[1].missed, 1u);
    a.poll(at(kPeriodMs + 60));
    ASSERT_EQ(a.ready(), 1u);
    const auto set = a.pop();
    EXPECT_EQ(set->trigger_index, 1u);
    for (const auto& [name, f] : set->cameras) EXPECT_EQ(f.status, CameraStatus::OK) << name;
}

TEST(TripletAssembler, AFrameForAClosedSetIsDiscardedAsLate) {
    TripletAssembler a(threeCameras());
    a.push(frame(0, 0, 0));
    a.push(frame(1, 0, 0));
    a.poll(at(100));  // set 0 closes without the right camera
    a.push(frame(2, 0, 0, 0.3));
    EXPECT_EQ(a.counters().cameras[2].late, 1u);
    EXPECT_EQ(a.counters().cameras[2].discarded, 1u);
    EXPECT_EQ(a.open(), 0u);
}

TEST(TripletAssembler, IndicesFollowElapsedPeriodsAndFrameIdsAcrossGapsWrapsAndRestarts) {
    TripletAssembler a(threeCameras());
    auto all = [&](std::uint64_t id_left, std::uint64_t id_mid, std::uint64_t id_right, int n) {
        a.push(frame(0, id_left, n));
        a.push(frame(1, id_mid, n));
        a.push(frame(2, id_right, n));
    };
    // Counters with different origins; the middle one wraps at 16 bits (GigE Vision 1.x block id).
    all(7, 65534, 300, 0);
    all(8, 65535, 301, 1);
    all(11, 3, 304, 4);      // triggers 2 and 3 were lost by every camera; the middle id wrapped (65535 -> 1)
    all(12, 4, 0, 5);        // the right camera restarted its counter
    all(13, 5, 1, 6);
    a.poll(at(6 * kPeriodMs + 100));
    std::vector<std::uint64_t> indices;
    while (auto s = a.pop()) indices.push_back(s->trigger_index);
    EXPECT_EQ(indices, (std::vector<std::uint64_t>{0, 1, 4, 5, 6}));
    const auto& c = a.counters();
    EXPECT_EQ(c.cameras[0].id_resyncs, 0u);
    EXPECT_EQ(c.cameras[1].id_resyncs, 1u) << "the wrap";
    EXPECT_EQ(c.cameras[2].id_resyncs, 1u) << "the restart";
}

TEST(TripletAssembler, FrameIdsSettleAnIndexThatTimeLeavesAmbiguous) {
    AssemblerSettings s = threeCameras();
    TripletAssembler a(s);
    for (std::size_t c = 0; c < 3; ++c) a.push(frame(c, 50, 0));
    // 2.5 periods later by the clock (a slow trigger), but every id says 2 triggers.
    const auto t = at(2.5 * kPeriodMs);
    for (std::size_t c = 0; c < 3; ++c) a.push({c, 52, t, t + 5ms, tiny(1)});
    a.poll(t + 100ms);
    a.pop();
    EXPECT_EQ(a.pop()->trigger_index, 2u);
}

TEST(TripletAssembler, WhenTheConsumerFallsBehindTheOldestSetsAreDiscarded) {
    AssemblerSettings s = threeCameras();
    s.queue_capacity = 2;
    TripletAssembler a(s);
    for (int n = 0; n < 5; ++n)
        for (std::size_t c = 0; c < 3; ++c) a.push(frame(c, n, n));
    a.poll(at(5 * kPeriodMs + 100));
    EXPECT_EQ(a.counters().sets_overflowed, 3u);
    EXPECT_EQ(a.counters().cameras[0].discarded, 3u);
    EXPECT_EQ(a.pop()->trigger_index, 3u);
    EXPECT_EQ(a.pop()->trigger_index, 4u);
    EXPECT_FALSE(a.pop());
}

TEST(TripletAssembler, RejectsInvalidSettings) {
    AssemblerSettings s = threeCameras();
    s.tolerance_ms = 17.0;  // half the 30 Hz period is 16.7 ms
    EXPECT_NE(s.validate().find("tolerance_ms"), std::string::npos);
    EXPECT_THROW(TripletAssembler{s}, std::invalid_argument);
    s = threeCameras();
    s.cameras = {"left", "left"};
    EXPECT_NE(s.validate().find("duplicate"), std::string::npos);
    s = threeCameras();
    s.min_cameras = 4;
    EXPECT_NE(s.validate().find("min_cameras"), std::string::npos);
}

TEST(ClockMapper, MapsADeviceClockToTheHostByTheShortestDelay) {
    ClockMapper m(8);
    const std::int64_t device0 = 5'000'000'000;  // the camera's own clock: 5 s since power-up
    const double delays_ms[] = {9.0, 4.0, 6.0, 4.5, 7.0};
    SteadyClock::time_point last{};
    for (int i = 0; i < 5; ++i) {
        const std::int64_t dev = device0 + static_cast<std::int64_t>(i * kPeriodMs * 1e6);
        const auto arrival = at(i * kPeriodMs + delays_ms[i]);
        last = m.map(dev, arrival);
    }
    // Device time + the smallest delay (4 ms) lands 4 ms after the true exposure time on the host.
    EXPECT_NEAR(msBetween(last, at(4 * kPeriodMs)), 4.0, 1e-3);
    // Frames of several cameras on one clock arrive slightly out of order: no reset.
    const auto shared = m.map(device0 + static_cast<std::int64_t>(4 * kPeriodMs * 1e6) - 300'000, at(4 * kPeriodMs + 8.0));
    EXPECT_NEAR(msBetween(shared, at(4 * kPeriodMs)), 4.0 - 0.3, 1e-3);
    // A clock that goes back by seconds (camera restarted) starts over.
    const auto again = m.map(1'000'000, at(200.0 + 3.0));
    EXPECT_NEAR(msBetween(again, at(200.0)), 3.0, 1e-3);
}

TEST(ClockMapper, AfterWarmUpTheOffsetMovesInSmallStepsSoThatOneTriggerStaysTogether) {
    ClockMapper m(128, 500'000, 2);  // 0.5 ms steps after 2 frames
    const std::int64_t dev0 = 1'000'000'000;
    m.map(dev0, at(30.0));                         // delay 30 ms
    m.map(dev0 + 33'333'333, at(33.333 + 30.0));   // warm-up
    // A much shorter delay appears: the offset moves 0.5 ms towards it, not 20 ms at once.
    const auto t = m.map(dev0 + 66'666'667, at(66.667 + 10.0));
    EXPECT_NEAR(msBetween(t, at(66.667)), 29.5, 1e-3);
}

TEST(Pixels, ConvertsMonoFormatsToTheSdkScale) {
    std::string err;
    const std::uint8_t mono8[] = {0, 128, 255, 7};
    auto img = convertImage(mono8, sizeof mono8, 2, 2, SensorFormat::Mono8, &err);
    ASSERT_TRUE(img) << err;
    EXPECT_EQ(img->format, PixelFormat::Mono8);
    EXPECT_EQ(img->bytes, std::vector<std::uint8_t>(mono8, mono8 + 4));

    const std::uint8_t mono12[] = {0xFF, 0x0F, 0x00, 0x08};  // 4095, 2048 little-endian
    img = convertImage(mono12, sizeof mono12, 2, 1, SensorFormat::Mono12, &err);
    ASSERT_TRUE(img) << err;
    EXPECT_EQ(img->format, PixelFormat::Mono16);
    const auto* px = reinterpret_cast<const std::uint16_t*>(img->bytes.data());
    EXPECT_EQ(px[0], 4095u << 4);
    EXPECT_EQ(px[1], 2048u << 4);

    // A = 0xABC, B = 0x123 in both 12-bit packings.
    const std::uint8_t gev[] = {0xAB, 0x3C, 0x12};
    img = convertImage(gev, sizeof gev, 2, 1, SensorFormat::Mono12Packed, &err);
    ASSERT_TRUE(img) << err;
    px = reinterpret_cast<const std::uint16_t*>(img->bytes.data());
    EXPECT_EQ(px[0], 0xABCu << 4);
    EXPECT_EQ(px[1], 0x123u << 4);
    const std::uint8_t pfnc[] = {0xBC, 0x3A, 0x12};
    img = convertImage(pfnc, sizeof pfnc, 2, 1, SensorFormat::Mono12p, &err);
    ASSERT_TRUE(img) << err;
    px = reinterpret_cast<const std::uint16_t*>(img->bytes.data());
    EXPECT_EQ(px[0], 0xABCu << 4);
    EXPECT_EQ(px[1], 0x123u << 4);

    EXPECT_FALSE(convertImage(mono12, 3, 2, 1, SensorFormat::Mono12, &err));
    EXPECT_NE(err.find("needs 4 bytes"), std::string::npos) << err;
    EXPECT_EQ(sensorFormatFromPfnc(pfncCode(SensorFormat::Mono12)), SensorFormat::Mono12);
    EXPECT_EQ(sensorFormatFromName("Mono12p"), SensorFormat::Mono12p);
}

namespace {

std::string settingsError(const std::string& text) {
    const auto json = config::parseJson(text, "site.json");
    try {
        readRigSettings(config::JsonReader(json, "site.json", "/frame_source/params"));
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(RigSettings, ReadsAFullConfiguration) {
    const auto json = config::parseJson(R"({
        "cameras": [{"name": "left", "serial": "22012345", "exposure_us": 800},
                    {"name": "middle", "address": "10.0.0.12"},
                    {"name": "right", "device_id": "Basler-22012347", "trigger_source": "Line3"}],
        "pixel_format": "Mono12", "exposure_us": 1000, "gain_db": 3, "rate_hz": 30,
        "trigger": {"mode": "hardware", "source": "Line1", "activation": "RisingEdge"},
        "timestamps": "shared", "tolerance_ms": 1.5, "min_cameras": 2, "features": {"BslLightControlMode": "Off", "Gamma": 1}
    })", "site.json");
    const auto s = readRigSettings(config::JsonReader(json, "site.json", "/frame_source/params"));
    ASSERT_EQ(s.cameras.size(), 3u);
    EXPECT_EQ(s.cameras[0].selector, Selector::SerialNumber);
    EXPECT_EQ(s.cameras[1].selector, Selector::Address);
    EXPECT_EQ(s.cameras[2].selector, Selector::DeviceId);
    EXPECT_EQ(s.cameras[2].trigger_source, "Line3");
    EXPECT_EQ(s.cameras[0].exposure_us, 800.0);
    EXPECT_EQ(s.pixel_format, SensorFormat::Mono12);
    EXPECT_EQ(s.timestamps, TimestampSource::Shared);
    EXPECT_EQ(s.trigger, TriggerMode::Hardware);
    EXPECT_EQ(s.features, "BslLightControlMode=Off Gamma=1");
    EXPECT_EQ(s.bufferCount(), 8) << "a quarter of a second at 30 Hz";
    EXPECT_DOUBLE_EQ(s.maxWaitMs(), 50.0);

    const auto software = config::parseJson(
        R"({"cameras": [{"name": "left", "serial": "1"}, {"name": "middle", "serial": "2"}], "trigger": {"mode": "software"}})",
        "site.json");
    EXPECT_EQ(readRigSettings(config::JsonReader(software, "site.json", "/frame_source/params")).trigger, TriggerMode::Software);
}

TEST(RigSettings, ErrorsNameTheField) {
    const std::string cams = R"("cameras": [{"name": "left", "serial": "1"}, {"name": "middle", "serial": "2"}])";
    EXPECT_EQ(settingsError("{" + cams + R"(, "pixel_format": "Mono14"})"),
              "site.json: /frame_source/params/pixel_format: expected one of Mono8, Mono10, Mono12, Mono12Packed, "
              "Mono12p, Mono16; got \"Mono14\"");
    EXPECT_NE(settingsError(R"({"cameras": [{"name": "left"}]})").find("/frame_source/params/cameras/0: expected exactly one of serial"),
              std::string::npos);
    EXPECT_NE(settingsError(R"({"cameras": [{"name": "left", "serial": "1"}, {"name": "left", "serial": "2"}]})")
                  .find("/frame_source/params/cameras/1/name: duplicate camera name 'left'"),
              std::string::npos);
    EXPECT_NE(settingsError("{" + cams + R"(, "tolerance_ms": 20})").find("/frame_source/params/tolerance_ms"), std::string::npos);
    EXPECT_EQ(settingsError("{" + cams + R"(, "trigger": {"mode": "sometimes"}})"),
              "site.json: /frame_source/params/trigger/mode: expected \"hardware\", \"software\" or \"free_run\", got "
              "\"sometimes\"");
    EXPECT_NE(settingsError("{" + cams + R"(, "exposure": 100})").find("/frame_source/params/exposure: unknown key"),
              std::string::npos);
    EXPECT_NE(settingsError("{" + cams + R"(, "features": {"Gain Raw": 1}})").find("/frame_source/params/features/Gain Raw"),
              std::string::npos);
    EXPECT_NE(settingsError(R"({"cameras": []})").find("/frame_source/params/cameras: expected at least one camera"),
              std::string::npos);
}
