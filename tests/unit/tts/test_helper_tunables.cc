// SPDX-License-Identifier: LGPL-2.1-or-later
// The GLIBC_TUNABLES the Festival helper is started with (helper_process.h):
// huge pages for its malloc, the caller's own tunables kept.
#include <gtest/gtest.h>

#include "tts/helper_process.h"

namespace miketalk {
namespace {

TEST(HelperMallocTunables, AddsHugePagesWhenNoneAreSet) {
  EXPECT_EQ(helperMallocTunables(nullptr), "glibc.malloc.hugetlb=1");
  EXPECT_EQ(helperMallocTunables(""), "glibc.malloc.hugetlb=1");
}

TEST(HelperMallocTunables, KeepsTheCallersTunablesBeforeIt) {
  EXPECT_EQ(helperMallocTunables("glibc.malloc.check=3"), "glibc.malloc.check=3:glibc.malloc.hugetlb=1");
  EXPECT_EQ(helperMallocTunables("glibc.malloc.check=3:glibc.malloc.tcache_count=0"),
            "glibc.malloc.check=3:glibc.malloc.tcache_count=0:glibc.malloc.hugetlb=1");
}

TEST(HelperMallocTunables, TheCallersOwnHugePageChoiceStands) {
  EXPECT_EQ(helperMallocTunables("glibc.malloc.hugetlb=0"), "glibc.malloc.hugetlb=0");
  EXPECT_EQ(helperMallocTunables("glibc.malloc.check=3:glibc.malloc.hugetlb=2"),
            "glibc.malloc.check=3:glibc.malloc.hugetlb=2");
  // A name that only starts like it is another tunable.
  EXPECT_EQ(helperMallocTunables("glibc.malloc.hugetlbx=0"),
            "glibc.malloc.hugetlbx=0:glibc.malloc.hugetlb=1");
}

}  // namespace
}  // namespace miketalk
