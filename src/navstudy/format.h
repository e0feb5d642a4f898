// The social-navigation study's deployment log, `hindsight.socialnav/1`.
#pragma once

namespace hindsight::navstudy {

inline constexpr const char* kSocialNavFormat = "hindsight.socialnav/1";

}  // namespace hindsight::navstudy
