#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/memory.h"
#include "core/util/parallel.h"
#include "core/util/progress.h"

namespace boresight {
namespace {

using ::testing::HasSubstr;

// Digests from FIPS 180-4 / NIST CSRC examples ("abc" and the 448-bit message) and the
// empty-string digest.
TEST(Sha256Test, MatchesPublishedDigests) {
  EXPECT_EQ(Sha256OfBytes(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256OfBytes("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256OfBytes("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

// The CPU's SHA instructions (where it has them) and the portable code agree on every length
// around the block and padding boundaries and on a few megabytes of random bytes.
TEST(Sha256Test, CpuInstructionsAndPortableCodeAgree) {
  std::mt19937 rng(7);
  std::string bytes;
  for (int n = 0; n < 300; ++n) {
    EXPECT_EQ(detail::Sha256OfBytesWith(bytes, true), detail::Sha256OfBytesWith(bytes, false)) << n;
    bytes.push_back(static_cast<char>(rng()));
  }
  std::string big(3 * 1024 * 1024 + 17, '\0');
  for (char& c : big) c = static_cast<char>(rng());
  EXPECT_EQ(detail::Sha256OfBytesWith(big, true), detail::Sha256OfBytesWith(big, false));
  EXPECT_EQ(Sha256OfBytes(big), detail::Sha256OfBytesWith(big, false));
  std::cout << "SHA instructions " << (detail::Sha256CpuExtensionsAvailable() ? "used" : "absent")
            << "\n";
}

TEST(AtomicFileTest, WritesReplacesAndReadsBack) {
  const std::string path = "atomic_test.txt";
  WriteFileAtomically(path, "first version\n");
  WriteFileAtomically(path, "second version\n");
  EXPECT_EQ(ReadWholeFile(path), "second version\n");
  EXPECT_EQ(Sha256OfFile(path), Sha256OfBytes("second version\n"));
  std::atomic<bool> stop{false};
  EXPECT_EQ(Sha256OfFile(path, &stop), Sha256OfBytes("second version\n"));
  stop = true;  // the background hashing of a flight's files is stopped this way
  EXPECT_THROW(Sha256OfFile(path, &stop), Cancelled);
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

// Names of the files in `folder`, sorted.
std::vector<std::string> FilesIn(const std::string& folder) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string FreshFolder(const std::string& name) {
  std::filesystem::remove_all(name);
  std::filesystem::create_directories(name);
  return name;
}

TEST(StagedOutputsTest, CommitReplacesEveryFileAndLeavesNoTemporaryFile) {
  const std::string folder = FreshFolder("staged_commit");
  WriteFileAtomically(folder + "/a.yaml", "old a\n");
  StagedOutputs outputs;
  outputs.Stage(folder + "/a.yaml", "new a\n");
  outputs.Stage(folder + "/b.json", "new b\n");
  // Staged, not yet visible: the previous version is still in place.
  EXPECT_EQ(ReadWholeFile(folder + "/a.yaml"), "old a\n");
  EXPECT_EQ(FilesIn(folder).size(), 3u);  // a.yaml and two temporary files
  outputs.Commit();
  EXPECT_EQ(ReadWholeFile(folder + "/a.yaml"), "new a\n");
  EXPECT_EQ(ReadWholeFile(folder + "/b.json"), "new b\n");
  EXPECT_EQ(FilesIn(folder), (std::vector<std::string>{"a.yaml", "b.json"}));
}

TEST(StagedOutputsTest, AnUncommittedSetLeavesThePreviousFilesAsTheyWere) {
  const std::string folder = FreshFolder("staged_discard");
  WriteFileAtomically(folder + "/a.yaml", "old a\n");
  {
    StagedOutputs outputs;
    outputs.Stage(folder + "/a.yaml", "new a\n");
    outputs.Stage(folder + "/b.json", "new b\n");
  }  // e.g. the run was interrupted before Commit
  EXPECT_EQ(ReadWholeFile(folder + "/a.yaml"), "old a\n");
  EXPECT_EQ(FilesIn(folder), (std::vector<std::string>{"a.yaml"}));
}

TEST(StagedOutputsTest, AFullDiskLeavesThePreviousFileAndNoPartialOne) {
  // A file size limit makes write() fail (EFBIG) as a full disk does (ENOSPC), mid-file.
  const std::string folder = FreshFolder("staged_full_disk");
  WriteFileAtomically(folder + "/calibration.yaml", "previous calibration\n");
  const std::string big(64 * 1024, 'x');
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto saved_handler = signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message = "no error";
  try {
    StagedOutputs outputs;
    outputs.Stage(folder + "/report.json", "small report\n");
    outputs.Stage(folder + "/calibration.yaml", big);
    outputs.Commit();
  } catch (const Error& e) {
    message = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &saved);
  signal(SIGXFSZ, saved_handler);
  EXPECT_THAT(message, HasSubstr(folder + "/calibration.yaml: cannot write: File too large"));
  EXPECT_EQ(ReadWholeFile(folder + "/calibration.yaml"), "previous calibration\n");
  EXPECT_EQ(FilesIn(folder), (std::vector<std::string>{"calibration.yaml"}));
}

TEST(StagedOutputsTest, AReadOnlyFolderIsNamedAndLeftAsItWas) {
  if (::geteuid() == 0) {
    // Root writes into folders without write permission; sysfs refuses new files even to root.
    const std::string path = "/sys/boresight-calibration.yaml";
    ASSERT_FALSE(std::filesystem::exists(path));
    std::string message = "no error";
    try {
      WriteFileAtomically(path, "new\n");
    } catch (const Error& e) {
      message = e.what();
    }
    EXPECT_THAT(message, HasSubstr(path + ": cannot create: Permission denied"));
    EXPECT_FALSE(std::filesystem::exists(path));
    return;
  }
  const std::string folder = FreshFolder("staged_read_only");
  WriteFileAtomically(folder + "/calibration.yaml", "previous calibration\n");
  std::filesystem::permissions(
      folder, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  std::string message = "no error";
  try {
    WriteFileAtomically(folder + "/calibration.yaml", "new\n");
  } catch (const Error& e) {
    message = e.what();
  }
  std::filesystem::permissions(folder, std::filesystem::perms::owner_all);
  EXPECT_THAT(message, HasSubstr(folder + "/calibration.yaml: cannot create: Permission denied"));
  EXPECT_EQ(ReadWholeFile(folder + "/calibration.yaml"), "previous calibration\n");
  EXPECT_EQ(FilesIn(folder), (std::vector<std::string>{"calibration.yaml"}));
}

TEST(StagedOutputsTest, TemporaryFilesAreHiddenBesideTheTarget) {
  const std::string pid = std::to_string(::getpid());
  EXPECT_EQ(TemporaryPathFor("out/calibration.yaml"), "out/.calibration.yaml.tmp-" + pid);
  EXPECT_EQ(TemporaryPathFor("report.json"), ".report.json.tmp-" + pid);
}

}  // namespace
}  // namespace boresight

namespace boresight {
namespace {

// Every index once, on at most the pool's threads, call after call; the first error comes back
// after the call and the pool keeps working.
// Pages of an anonymous mapping that are resident (mincore).
std::size_t ResidentPages(void* data, std::size_t bytes) {
  const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  std::vector<unsigned char> resident((bytes + page - 1) / page);
  if (mincore(data, bytes, resident.data()) != 0) return 0;
  return static_cast<std::size_t>(
      std::count_if(resident.begin(), resident.end(), [](unsigned char r) { return r & 1; }));
}

TEST(PagePopulatorTest, FaultsInTheQueuedRangesAndLeavesTheContents) {
  const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  const std::size_t bytes = 4096 * page;
  void* mapping = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(mapping, MAP_FAILED);
  auto* data = static_cast<unsigned char*>(mapping);
  data[0] = 7;  // one page written by hand
  data[3000 * page] = 9;
  EXPECT_EQ(ResidentPages(data, bytes), 2u);
  {
    PagePopulator populator;
    populator.Populate(data + 1, 1000 * page);  // not page-aligned: its first page too
    populator.Populate(data + 2000 * page, 2000 * page);
    populator.Wait();
    const std::size_t resident = ResidentPages(data, bytes);
    if (resident == 2u) {
      munmap(mapping, bytes);
      GTEST_SKIP() << "this kernel does not populate pages (MADV_POPULATE_WRITE, Linux 5.14+)";
    }
    EXPECT_GE(resident, 3001u);         // pages 0..1000 and 2000..3999
    EXPECT_LE(resident, 3001u + 512u);  // and not much more (a huge page at most each side)
    EXPECT_EQ(data[0], 7);
    EXPECT_EQ(data[3000 * page], 9);
    EXPECT_EQ(data[1500 * page], 0);
    populator.Populate(nullptr, 10);  // nothing
    populator.Populate(data, 0);
  }  // the thread stops with the populator
  munmap(mapping, bytes);
}

TEST(PageBlockTest, IsZeroedAlignedAndGoesBackToTheKernelWhenDestroyed) {
  const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  const std::size_t bytes = (std::size_t{5} << 20) + 3;  // not a whole number of pages
  PageBlock block(bytes, true);
  ASSERT_NE(block.data(), nullptr);
  EXPECT_EQ(block.bytes(), bytes);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(block.data()) % (std::uintptr_t{2} << 20), 0u);
  auto* data = static_cast<unsigned char*>(block.data());
  EXPECT_EQ(std::count(data, data + bytes, 0), static_cast<std::ptrdiff_t>(bytes));
  data[0] = 1;
  data[bytes - 1] = 2;  // the last byte is writable
  // Moved: the memory goes with it, once.
  PageBlock moved = std::move(block);
  EXPECT_EQ(block.data(), nullptr);
  EXPECT_EQ(moved.data(), data);
  EXPECT_EQ(data[bytes - 1], 2);
  PageBlock other(page, false);
  other = std::move(moved);
  EXPECT_EQ(other.data(), data);
  // Destroyed: its pages are no longer mapped (mincore fails with ENOMEM on unmapped memory).
  other = PageBlock();
  unsigned char resident = 0;
  EXPECT_NE(mincore(data, page, &resident), 0);
  EXPECT_EQ(errno, ENOMEM);
  EXPECT_EQ(PageBlock(0, false).data(), nullptr);
}

TEST(ThreadPoolTest, RunsEveryIndexOnceCallAfterCallAndRethrows) {
  for (int threads : {1, 2, 4}) {
    ThreadPool pool(threads);
    ASSERT_EQ(pool.size(), static_cast<std::size_t>(threads));
    for (std::size_t call = 0; call < 200; ++call) {
      const std::size_t count = call % 17;
      std::vector<int> hits(count, 0);
      pool.ForEach(count, [&](std::size_t i, std::size_t thread) {
        ++hits[i];
        ASSERT_LT(thread, pool.size());
      });
      for (std::size_t i = 0; i < count; ++i) ASSERT_EQ(hits[i], 1) << threads << " " << call;
    }
    std::atomic<int> ran{0};
    EXPECT_THROW(pool.ForEach(64,
                              [&](std::size_t i, std::size_t) {
                                ++ran;
                                if (i == 3) throw Error("task 3 failed");
                              }),
                 Error);
    EXPECT_LE(ran.load(), 64);
    std::vector<double> squares(100, 0.0);
    pool.ForEach(squares.size(), [&](std::size_t i, std::size_t) { squares[i] = double(i * i); });
    for (std::size_t i = 0; i < squares.size(); ++i) EXPECT_EQ(squares[i], double(i * i));
  }
}

}  // namespace
}  // namespace boresight
