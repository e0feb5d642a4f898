#include "storage/field_error.h"

#include <gtest/gtest.h>

namespace hindsight {
namespace {

TEST(FieldErrorTest, HasTheHouseShapeWithOrWithoutASubject) {
  EXPECT_EQ(FieldError("demo.json", "scene \"truck-0007\"", "replans[3].executed", "120",
                       "must be in [0, 64)"),
            "demo.json: scene \"truck-0007\": replans[3].executed = 120: must be in [0, 64)");
  EXPECT_EQ(FieldError("log.jsonl:4", "", "format", "\"x\"", "must be y"),
            "log.jsonl:4: format = \"x\": must be y");
  EXPECT_EQ(FieldError("s.db", "deployment \"d\"", "seed", "<missing>", "required"),
            "s.db: deployment \"d\": seed = <missing>: required");
}

TEST(FieldErrorTest, ControlCharactersInFieldAndValueAreEscapedToKeepOneLine) {
  EXPECT_FALSE(HasControlCharacter("stopped_truck-0007 é"));
  EXPECT_TRUE(HasControlCharacter("a\tb"));
  EXPECT_TRUE(HasControlCharacter(std::string_view("\x7f", 1)));
  EXPECT_EQ(EscapeControl("plain"), "plain");
  EXPECT_EQ(EscapeControl("a\nb\tc\rd\x1b"), "a\\nb\\tc\\rd\\x1b");
  EXPECT_EQ(FieldError("f", "", "states.a\nb", "x\ty", "r"), "f: states.a\\nb = x\\ty: r");
}

}  // namespace
}  // namespace hindsight
