// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include "common/data_dir.h"
#include <glib.h>

#include "common/error.h"

TEST(Error, DescribeNamesWhere) {
  EXPECT_EQ(miketalk::Error("bad", "f.txt").describe(), "f.txt: bad");
  EXPECT_EQ(miketalk::Error("bad").describe(), "bad");
}

TEST(DataDir, FollowsEnvironment) {
  const char* old = g_getenv("MIKETALK_DATA_DIR");
  const std::string saved = old ? old : "";
  g_setenv("MIKETALK_DATA_DIR", "/x/y", TRUE);
  EXPECT_EQ(miketalk::defaultModelDir(), "/x/y/models/default");
  EXPECT_EQ(miketalk::phoneMapPath("radio"), "/x/y/phonemaps/radio.phonemap");
  g_unsetenv("MIKETALK_DATA_DIR");
  EXPECT_EQ(miketalk::dataDir(), MIKETALK_DATADIR);
  if (old) g_setenv("MIKETALK_DATA_DIR", saved.c_str(), TRUE);
}
