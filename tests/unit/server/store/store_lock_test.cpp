// SPDX-License-Identifier: Apache-2.0
// DbLock (who uses a DB file: issue 14.1, 14.3) and read-only opens that leave no file
// behind (issue 14.9), on real files in temp dirs.
#include <csignal>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "server/store/db_lock.h"
#include "store_test_util.h"

namespace caustics::store {
namespace {

using testing::TempDir;

TEST(DbLock, ServerExcludesEveryoneRendersShare) {
    TempDir dir;
    const auto db = dir / "cache.db";
    EXPECT_FALSE(DbLock::in_use(db).value());  // no lock file yet: nobody
    EXPECT_FALSE(std::filesystem::exists(db_lock_path(db)));  // probing creates nothing
    {
        auto a = DbLock::acquire(db, LockMode::shared);
        ASSERT_TRUE(a.has_value()) << a.error().message;
        auto b = DbLock::acquire(db, LockMode::shared);  // a second render on the DB
        ASSERT_TRUE(b.has_value()) << b.error().message;
        EXPECT_TRUE(DbLock::in_use(db).value());
        auto server = DbLock::acquire(db, LockMode::exclusive);
        ASSERT_FALSE(server.has_value());
        EXPECT_NE(server.error().message.find("in use by another process"), std::string::npos)
            << server.error().message;
    }
    EXPECT_FALSE(DbLock::in_use(db).value());  // released with the last holder
    auto server = DbLock::acquire(db, LockMode::exclusive);
    ASSERT_TRUE(server.has_value()) << server.error().message;
    EXPECT_FALSE(DbLock::acquire(db, LockMode::exclusive).has_value());  // one server
    auto render = DbLock::acquire(db, LockMode::shared);
    ASSERT_FALSE(render.has_value());
    EXPECT_NE(render.error().message.find("a caustics-server"), std::string::npos);
    // Another spelling of the same file finds the same lock.
    std::ofstream(db).put('x');  // the DB exists (a symlink to a missing file is itself)
    std::filesystem::create_directory(dir / "sub");
    std::filesystem::create_symlink(db, dir / "sub" / "link.db");
    EXPECT_FALSE(DbLock::acquire(dir / "sub" / "link.db", LockMode::shared).has_value());
    EXPECT_FALSE(DbLock::acquire(dir / "sub" / ".." / "cache.db", LockMode::shared));
}

TEST(DbLock, AKilledHolderReleasesIt) {
    TempDir dir;
    const auto db = dir / "cache.db";
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        auto lock = DbLock::acquire(db, LockMode::shared);
        const char byte = lock ? 'y' : 'n';
        (void)!::write(ready[1], &byte, 1);
        for (;;)
            ::pause();
    }
    char byte = 0;
    ASSERT_EQ(::read(ready[0], &byte, 1), 1);
    ASSERT_EQ(byte, 'y');
    EXPECT_TRUE(DbLock::in_use(db).value());
    EXPECT_FALSE(DbLock::acquire(db, LockMode::exclusive).has_value());
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ::close(ready[0]);
    ::close(ready[1]);
    EXPECT_FALSE(DbLock::in_use(db).value());  // the kernel dropped the dead one's lock
    EXPECT_TRUE(DbLock::acquire(db, LockMode::exclusive).has_value());
}

TEST(StoreReadOnly, LeavesNoWalOrShmFileBehind) {
    TempDir dir;
    const auto path = dir / "cache.db";
    const auto t = testing::random_table(7, scene::Chain::R, 300);
    {
        auto store = testing::open_store(path);
        testing::put(*store, t, {});
    }
    ASSERT_FALSE(std::filesystem::exists(dir / "cache.db-wal"));  // a clean close
    const auto before = testing::file_bytes(path);
    {
        auto ro = testing::open_store(path, nullptr, true);
        ASSERT_TRUE(ro);
        auto back = ro->get_table(t.header().key, ReadMode::inspect).value();
        ASSERT_TRUE(back);
        EXPECT_TRUE(testing::identical(*back, t));
        EXPECT_EQ(ro->list_tables(std::nullopt).value().size(), 1u);
        EXPECT_EQ(ro->integrity_check().value(), "ok");
        EXPECT_FALSE(std::filesystem::exists(dir / "cache.db-wal"));
        EXPECT_FALSE(std::filesystem::exists(dir / "cache.db-shm"));
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "cache.db-wal"));
    EXPECT_FALSE(std::filesystem::exists(dir / "cache.db-shm"));
    EXPECT_EQ(testing::file_bytes(path), before);
}

TEST(StoreReadOnly, SeesWhatALiveWriterCommitted) {
    // With a writer open (a -wal file exists) the read-only open is the normal one, so
    // commits still in the WAL are read.
    TempDir dir;
    const auto path = dir / "cache.db";
    auto writer = testing::open_store(path);
    const auto t = testing::random_table(8, scene::Chain::R, 300);
    testing::put(*writer, t, {});
    ASSERT_TRUE(std::filesystem::exists(dir / "cache.db-wal"));
    auto ro = testing::open_store(path, nullptr, true);
    ASSERT_TRUE(ro);
    EXPECT_TRUE(ro->find_table(t.header().key).value().has_value());
}

}  // namespace
}  // namespace caustics::store
