// SPDX-License-Identifier: Apache-2.0
#include "common/util/excerpt.h"

#include <string>

#include <gtest/gtest.h>

namespace caustics {
namespace {

TEST(Excerpt, KeepsShortPrintableTextAndUtf8Letters) {
    EXPECT_EQ(excerpt("glass"), "glass");
    EXPECT_EQ(excerpt("verre \xc3\xa9tir\xc3\xa9"), "verre \xc3\xa9tir\xc3\xa9");
    EXPECT_EQ(excerpt(""), "");
}

TEST(Excerpt, EscapesControlBytesInvalidUtf8AndBackslash) {
    EXPECT_EQ(excerpt("\x1b[2J\a"), "\\x1b[2J\\x07");
    EXPECT_EQ(excerpt(std::string("a\0b", 3)), "a\\x00b");
    EXPECT_EQ(excerpt("\xff\xfe\x7f"), "\\xff\\xfe\\x7f");
    EXPECT_EQ(excerpt("\xc2\x9b"), "\\xc2\\x9b");          // C1 control (CSI)
    EXPECT_EQ(excerpt("\xc0\xaf"), "\\xc0\\xaf");          // overlong '/'
    EXPECT_EQ(excerpt("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
    EXPECT_EQ(excerpt("\xe2\x82"), "\\xe2\\x82");          // cut sequence
    EXPECT_EQ(excerpt("a\\b"), "a\\x5cb");
}

TEST(Excerpt, CutsLongTextAndSaysHowLong) {
    const std::string big(50u << 20, 'x');
    const std::string e = excerpt(big);
    EXPECT_EQ(e, std::string(k_excerpt_chars, 'x') + "... (52428800 bytes)");
    EXPECT_EQ(excerpt(std::string(k_excerpt_chars, 'y')), std::string(k_excerpt_chars, 'y'));
    EXPECT_EQ(excerpt("\x01\x02\x03", 2), "\\x01\\x02... (3 bytes)");
}

}  // namespace
}  // namespace caustics
