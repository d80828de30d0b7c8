// Conventions of the timed frame loop that dpview and dpbench share, so that
// their frame times and their moving light mean the same thing.
#pragma once

#include <dp/camera.hpp>

#include <glm/vec3.hpp>

#include <vector>

namespace dp::render {

// The moving light turns the default light this far about the view's up axis every frame.
inline constexpr double k_moving_light_degrees_per_frame = 10.0;

// The light of frame `frame` (from 0): default_light_position, turned when the light moves.
glm::vec3 frame_light_position(const Camera& camera, int frame, bool moving_light);

// The median (0 for none): frame times are reported as the median of the frames drawn,
// so the first frame's warm-up does not count.
double median(std::vector<double> values);

} // namespace dp::render
