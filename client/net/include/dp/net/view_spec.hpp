// Views named on command lines: "NAME" or "NAME@F", NAME one of
// camera_for_view()'s directions (front, back, left, right, top, bottom,
// three-quarter) framing the model, F a factor on the camera's distance to
// the model's centre (0.4: a close-up of that side); `up` is the model's up
// axis (camera_for_view()).
#pragma once

#include <dp/error.hpp>
#include <dp/protocol/messages.hpp>

#include <cstdint>
#include <string_view>

namespace dp::net {

Result<protocol::View> view_for_spec(std::string_view spec, const StoreHeader& model, std::uint32_t viewport_width,
                                     std::uint32_t viewport_height, UpAxis up = UpAxis::z);

} // namespace dp::net
