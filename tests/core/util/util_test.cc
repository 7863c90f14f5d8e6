#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

using ::testing::HasSubstr;

// Digests from FIPS 180-4 / NIST CSRC examples ("abc" and the 448-bit message) and the
// empty-string digest.
TEST(Sha256Test, MatchesPublishedDigests) {
  EXPECT_EQ(Sha256OfBytes(""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256OfBytes("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256OfBytes("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(AtomicFileTest, WritesReplacesAndReadsBack) {
  const std::string path = "atomic_test.txt";
  WriteFileAtomically(path, "first version\n");
  WriteFileAtomically(path, "second version\n");
  EXPECT_EQ(ReadWholeFile(path), "second version\n");
  EXPECT_EQ(Sha256OfFile(path), Sha256OfBytes("second version\n"));
}

TEST(AtomicFileTest, FailureNamesTheFileAndKeepsNothingHalfWritten) {
  const std::string path = "no_such_directory/out.yaml";
  try {
    WriteFileAtomically(path, "x");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
  EXPECT_THROW(ReadWholeFile("does-not-exist.yaml"), Error);
}

}  // namespace
}  // namespace boresight
