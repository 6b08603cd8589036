/*
 * pcl_dss: tests of pcl/dss/common/atomic_file.h
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl/dss/common/atomic_file.h>

#include "dss_test_utils.h"
#include "io/io_test_helpers.h"

#include <gtest/gtest.h>

#include <random>

namespace fs = std::filesystem;
using namespace pcl::dss;
using pcl::dss::test::countTemporaries;
using pcl::dss::test::readBytes;
using pcl::dss::test::writeBytes;

TEST (AtomicFile, TemporaryNameIsASiblingAndKeepsTheExtension)
{
  const std::string t = temporaryPathFor ("/a/b/picture.png");
  EXPECT_EQ (fs::path (t).parent_path (), fs::path ("/a/b"));
  EXPECT_EQ (fs::path (t).extension (), ".png");
  EXPECT_NE (t, temporaryPathFor ("/a/b/picture.png")); // unique
}

TEST (AtomicFile, WriteStringCreatesParentsAndReplaces)
{
  const fs::path dir = test::tempDir ("atomic");
  const fs::path p = dir / "x" / "y" / "f.txt";
  atomicWriteString (p.string (), "hello");
  EXPECT_EQ (readFileToString (p.string ()), "hello");
  // random binary content, replacing the old one
  std::mt19937 rng (test::testSeed ());
  std::string data (100000, '\0');
  for (char& c : data)
    c = static_cast<char> (rng () & 0xFF);
  atomicWriteString (p.string (), data);
  EXPECT_EQ (readBytes (p), data);
  EXPECT_EQ (countTemporaries (dir), 0);
  fs::remove_all (dir);
}

TEST (AtomicFile, FailingWriterLeavesTheOldFileAndNoTemporary)
{
  const fs::path dir = test::tempDir ("atomic");
  const fs::path p = dir / "f.txt";
  writeBytes (p, "old");
  EXPECT_THROW (atomicWrite (p.string (),
                             [] (const std::string& tmp) {
                               writeBytes (tmp, "half-writ");
                               throw std::runtime_error ("disk on fire");
                             }),
                std::runtime_error);
  EXPECT_EQ (readBytes (p), "old");
  EXPECT_EQ (countTemporaries (dir), 0);
  // a writer that produces nothing is an error too
  EXPECT_THROW (atomicWrite (p.string (), [] (const std::string&) {}), IOError);
  EXPECT_EQ (readBytes (p), "old");
  fs::remove_all (dir);
}

TEST (AtomicFile, WritingOverAFolderFails)
{
  const fs::path dir = test::tempDir ("atomic");
  fs::create_directories (dir / "sub");
  test::expectIOError ([&] { atomicWriteString ((dir / "sub").string (), "x"); }, (dir / "sub").string (),
                       "it is a folder");
  EXPECT_TRUE (fs::is_directory (dir / "sub"));
  fs::remove_all (dir);
}

TEST (AtomicFile, FolderIsReplacedWholeOrNotAtAll)
{
  const fs::path dir = test::tempDir ("atomic");
  const fs::path f = dir / "frame";
  atomicWriteFolder (f.string (), [] (const std::string& tmp) { writeBytes (fs::path (tmp) / "a.txt", "1"); });
  EXPECT_EQ (readBytes (f / "a.txt"), "1");
  // replace: the old content disappears
  atomicWriteFolder (f.string (), [] (const std::string& tmp) { writeBytes (fs::path (tmp) / "b.txt", "2"); });
  EXPECT_FALSE (fs::exists (f / "a.txt"));
  EXPECT_EQ (readBytes (f / "b.txt"), "2");
  // failure: the old folder stays as it was
  EXPECT_THROW (atomicWriteFolder (f.string (),
                                   [] (const std::string& tmp) {
                                     writeBytes (fs::path (tmp) / "c.txt", "3");
                                     throw IOError ("c.txt", "failed");
                                   }),
                IOError);
  EXPECT_EQ (readBytes (f / "b.txt"), "2");
  EXPECT_FALSE (fs::exists (f / "c.txt"));
  EXPECT_EQ (countTemporaries (dir), 0);
  // a file where the folder should go
  writeBytes (dir / "plain", "x");
  EXPECT_THROW (atomicWriteFolder ((dir / "plain").string (), [] (const std::string&) {}), IOError);
  EXPECT_EQ (readBytes (dir / "plain"), "x");
  EXPECT_EQ (countTemporaries (dir), 0);
  fs::remove_all (dir);
}

TEST (AtomicFile, CreateFolderMakesParentsOrNamesTheProblem)
{
  const fs::path dir = test::tempDir ("atomic");
  const fs::path deep = dir / "a" / "b" / "c";
  createFolder (deep.string ());
  EXPECT_TRUE (fs::is_directory (deep));
  createFolder (deep.string ()); // already there: nothing happens
  writeBytes (deep / "keep.txt", "k");
  createFolder (deep.string ());
  EXPECT_EQ (readBytes (deep / "keep.txt"), "k");
  // a file where the folder should go, or where one of its parents should go
  writeBytes (dir / "plain", "x");
  test::expectIOError ([&] { createFolder ((dir / "plain").string ()); }, (dir / "plain").string (),
                       "a file of that name exists");
  test::expectIOError ([&] { createFolder ((dir / "plain" / "sub").string ()); }, (dir / "plain" / "sub").string (),
                       "cannot create the folder");
  EXPECT_EQ (readBytes (dir / "plain"), "x");
  test::expectIOError ([&] { createFolder (""); }, "<empty path>", "empty name");
  fs::remove_all (dir);
}

TEST (AtomicFile, ReadFileErrorsNameTheFile)
{
  const fs::path dir = test::tempDir ("atomic");
  test::expectIOError ([&] { readFileToString ((dir / "nope.txt").string ()); }, "nope.txt", "file not found");
  test::expectIOError ([&] { readFileToString (dir.string ()); }, dir.string (), "not a regular file");
  writeBytes (dir / "empty", "");
  EXPECT_EQ (readFileToString ((dir / "empty").string ()), "");
  fs::remove_all (dir);
}
