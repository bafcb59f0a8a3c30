// Cutting the control stream into request lines, whatever the chunking.
#include <gtest/gtest.h>

#include "control/line_framer.h"

namespace lauv::bridge {
namespace {

std::vector<std::string> texts(const std::vector<FramedLine>& lines) {
  std::vector<std::string> out;
  for (const auto& l : lines) out.push_back(l.overlong ? "<overlong>" : l.text);
  return out;
}

TEST(LineFramer, SplitsLinesAcrossChunksAndDropsCarriageReturns) {
  LineFramer framer(100);
  EXPECT_EQ(texts(framer.feed("ab")), std::vector<std::string>{});
  EXPECT_EQ(framer.pending_bytes(), 2u);
  EXPECT_EQ(texts(framer.feed("c\nde\r\n\nf")), (std::vector<std::string>{"abc", "de", ""}));
  EXPECT_EQ(texts(framer.feed("\r")), std::vector<std::string>{});
  EXPECT_EQ(texts(framer.feed("\n")), std::vector<std::string>{"f"});
  EXPECT_EQ(framer.pending_bytes(), 0u);
}

TEST(LineFramer, ALineOfExactlyTheLimitPasses) {
  LineFramer framer(8);
  EXPECT_EQ(texts(framer.feed("12345678\n")), std::vector<std::string>{"12345678"});
  EXPECT_EQ(texts(framer.feed("1234")), std::vector<std::string>{});
  EXPECT_EQ(texts(framer.feed("5678\r")), std::vector<std::string>{});
  EXPECT_EQ(texts(framer.feed("\n")), std::vector<std::string>{"12345678"});
}

TEST(LineFramer, ALongerLineIsReportedOnceAtTheLimitAndSkippedToItsEnd) {
  LineFramer framer(8);
  EXPECT_EQ(texts(framer.feed("123456789")), std::vector<std::string>{"<overlong>"});
  EXPECT_EQ(framer.pending_bytes(), 0u);  // nothing of it is kept
  EXPECT_EQ(texts(framer.feed(std::string(1000, 'x'))), std::vector<std::string>{});
  EXPECT_EQ(texts(framer.feed("xx\nok\n")), std::vector<std::string>{"ok"});
  EXPECT_EQ(texts(framer.feed("123456789\n12345678\n")), (std::vector<std::string>{"<overlong>", "12345678"}));
  EXPECT_EQ(texts(framer.feed("12345678\rx\n")), std::vector<std::string>{"<overlong>"});
}

}  // namespace
}  // namespace lauv::bridge
