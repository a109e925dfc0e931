#include <gtest/gtest.h>

#include "test_files.hpp"
#include "trident/kernel/sha256.hpp"
#include "trident/sdk/errors.hpp"

using namespace trident::kernel;

TEST(Sha256, MatchesPublishedTestVectors) {
    // FIPS 180-2 examples.
    EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, FileDigestEqualsContentDigest) {
    trident::test::TempDir dir;
    std::string big(200000, 'x');
    for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>('a' + i % 26);
    const auto path = dir.write("blob.bin", big);
    EXPECT_EQ(sha256File(path), sha256Hex(big));
    EXPECT_THROW(sha256File(dir.path() / "absent"), trident::Error);
}
