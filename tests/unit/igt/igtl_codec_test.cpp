// OpenIGTLink encoding: v3 extended header and metadata byte layout, v1 messages, contents decoded
// by libOpenIGTLink, CRC and size checks, and a stream cut at every byte.
#include <gtest/gtest.h>

#include <igtlMessageHeader.h>
#include <igtlTransformMessage.h>

#include "test_util.hpp"
#include "trident/igt/igtl_codec.hpp"

using namespace trident::igt;

namespace {

std::uint64_t be(const std::string& s, std::size_t at, int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<unsigned char>(s[at + static_cast<std::size_t>(i)]);
    return v;
}

}  // namespace

TEST(IgtlCodec, TransformV3CarriesTheExtendedHeaderAndMetadata) {
    const auto m = igt_test::pose(0.1, -0.2, 0.3, {10.5, -20.25, 900.125});
    const auto t = std::chrono::system_clock::now();
    const MetaData meta{{"TransformStatus", "OK"}, {"TransformValid", "true"}};
    const std::string bytes = encodeTransform("handpieceToTracker", m, t, meta, 2, 77);
    // Header.
    EXPECT_EQ(be(bytes, 0, 2), 2U);
    EXPECT_EQ(bytes.substr(2, 9), "TRANSFORM");
    EXPECT_EQ(bytes.substr(14, 18), "handpieceToTracker");
    const std::size_t meta_header = 2 + 8 * 2;
    const std::size_t meta_body = std::string("TransformStatusOKTransformValidtrue").size();
    EXPECT_EQ(be(bytes, 42, 8), 12 + 48 + meta_header + meta_body);
    EXPECT_EQ(bytes.size(), 58 + 12 + 48 + meta_header + meta_body);
    // Extended header.
    EXPECT_EQ(be(bytes, 58, 2), 12U);
    EXPECT_EQ(be(bytes, 60, 2), meta_header);
    EXPECT_EQ(be(bytes, 62, 4), meta_body);
    EXPECT_EQ(be(bytes, 66, 4), 77U);
    // Metadata header after the 48-byte content: count 2, then (key size, encoding 3, value size).
    const std::size_t mh = 58 + 12 + 48;
    EXPECT_EQ(be(bytes, mh, 2), 2U);
    EXPECT_EQ(be(bytes, mh + 2, 2), 15U);
    EXPECT_EQ(be(bytes, mh + 4, 2), 3U);
    EXPECT_EQ(be(bytes, mh + 6, 4), 2U);
    EXPECT_EQ(bytes.substr(mh + meta_header), "TransformStatusOKTransformValidtrue");

    const Message d = decodeMessage(bytes);
    EXPECT_EQ(d.header_version, 2);
    EXPECT_EQ(d.type, "TRANSFORM");
    EXPECT_EQ(d.device, "handpieceToTracker");
    EXPECT_EQ(d.message_id, 77U);
    EXPECT_EQ(d.meta, meta);
    ASSERT_TRUE(d.transform);
    EXPECT_LT((d.transform->matrix() - m.matrix()).cwiseAbs().maxCoeff(), 1e-4);  // float32 on the wire
    EXPECT_LT(std::chrono::abs(d.time - t), std::chrono::microseconds(1));
}

TEST(IgtlCodec, VersionOneMessagesAreWhatLibOpenIgtLinkItselfWrites) {
    const auto m = igt_test::pose(0.4, 0.0, -0.1, {1, 2, 3});
    const std::string ours = encodeTransform("StylusToTracker", m, std::chrono::system_clock::time_point(std::chrono::seconds(1700000000)), {{"ignored", "x"}}, 1);
    auto lib = igtl::TransformMessage::New();
    lib->SetDeviceName("StylusToTracker");
    lib->SetTimeStamp(1700000000, 0);
    igtl::Matrix4x4 mat;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) mat[r][c] = static_cast<float>(m.matrix()(r, c));
    lib->SetMatrix(mat);
    lib->Pack();
    const std::string theirs(static_cast<const char*>(lib->GetPackPointer()), static_cast<std::size_t>(lib->GetPackSize()));
    EXPECT_EQ(ours, theirs);  // byte for byte, CRC included
    const auto d = decodeMessage(ours);
    EXPECT_EQ(d.header_version, 1);
    EXPECT_TRUE(d.meta.empty());
}

TEST(IgtlCodec, TrackingDataAndStatusRoundTrip) {
    std::vector<TrackingElement> elems = {{"handpieceToTracker", 2, igt_test::pose(0.1, 0, 0, {1, 2, 3})},
                                          {"referenceToTracker", 2, igt_test::pose(0, 0.2, 0, {4, 5, 6})}};
    const auto now = std::chrono::system_clock::now();
    const auto td = decodeMessage(encodeTrackingData("Tracker", elems, now, {{"FrameNumber", "12"}}, 2, 1));
    EXPECT_EQ(td.type, "TDATA");
    ASSERT_EQ(td.tracking.size(), 2U);
    EXPECT_EQ(td.tracking[1].name, "referenceToTracker");
    EXPECT_EQ(td.tracking[1].type, 2);
    EXPECT_LT((td.tracking[1].matrix.matrix() - elems[1].matrix.matrix()).cwiseAbs().maxCoeff(), 1e-4);
    EXPECT_EQ(td.meta.at("FrameNumber"), "12");
    const auto empty = decodeMessage(encodeTrackingData("Tracker", {}, now, {}, 2, 2));
    EXPECT_TRUE(empty.tracking.empty());

    const StatusContent s{status_code::kNotFound, 0, "MISSING", "tool handpiece: MISSING"};
    const auto st = decodeMessage(encodeStatus("handpieceToTracker", s, now, {{"Subject", "tool"}}, 2, 3));
    ASSERT_TRUE(st.status);
    EXPECT_EQ(st.status->code, status_code::kNotFound);
    EXPECT_EQ(st.status->error_name, "MISSING");
    EXPECT_EQ(st.status->message, "tool handpiece: MISSING");
    EXPECT_EQ(st.meta.at("Subject"), "tool");
}

TEST(IgtlCodec, CorruptAndShortMessagesAreRefused) {
    std::string bytes = encodeTransform("A", Eigen::Isometry3d::Identity(), std::chrono::system_clock::now(), {{"k", "v"}}, 2);
    std::string flipped = bytes;
    flipped[80] = static_cast<char>(flipped[80] ^ 0x01);
    EXPECT_THROW(decodeMessage(flipped), ProtocolError);
    EXPECT_THROW(decodeMessage(bytes.substr(0, 40)), ProtocolError);
    EXPECT_THROW(decodeMessage(bytes.substr(0, bytes.size() - 1)), ProtocolError);
    EXPECT_THROW(encodeTransform("a-device-name-over-20", Eigen::Isometry3d::Identity(), {}, {}, 2), std::invalid_argument);
}

TEST(IgtlCodec, StreamDecoderReassemblesMessagesFedOneByteAtATime) {
    std::string stream;
    for (int i = 0; i < 5; ++i) {
        stream += encodeTransform("T" + std::to_string(i), igt_test::pose(0, 0, 0.1 * i, {1.0 * i, 0, 0}),
                                  std::chrono::system_clock::now(), {{"FrameNumber", std::to_string(i)}}, 2);
        stream += encodeStatus("S", {1, 0, "OK", "ok"}, std::chrono::system_clock::now(), {}, 1);
    }
    StreamDecoder dec;
    std::vector<Message> got;
    for (char c : stream) {
        dec.feed(&c, 1);
        while (auto m = dec.next()) got.push_back(*m);
    }
    ASSERT_EQ(got.size(), 10U);
    EXPECT_EQ(got[4].device, "T2");
    EXPECT_EQ(got[4].meta.at("FrameNumber"), "2");
    EXPECT_EQ(got[5].type, "STATUS");
    EXPECT_EQ(dec.buffered(), 0U);
}
