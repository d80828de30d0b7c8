// dpbench --paper: the paper's Table 1 and Table 2 and a run-time-against-error
// sweep on this machine's OpenGL, 800 x 600, all in process: sampling and
// simplification with dp::simplify, stores built in memory, headless renders with
// dp_render, image errors with dp_client's image_compare.
#pragma once

#include <dp/error.hpp>

#include <string>

namespace dp::bench {

struct PaperOptions {
  bool quick = false;       // small grids and fewer settings (well under two minutes)
  std::string out;          // empty: bench/results/quick with quick, else bench/results
  int frames = 0;           // frames per timed render (their median); 0: 3 with quick, else 5
  std::string command_line; // as run, for run.json and summary.md
};

// Writes into the output folder:
//   table1.csv         per model, unsimplified and simplified: DPs, raw and dpq bytes,
//                      pre-processing seconds, fps diffuse / specular (moving light)
//   table2_test1.csv   teapot, same number of primitives: PSNR and fps per path
//   table2_steps.csv   every splat density tried for Test 2
//   table2_test2.csv   splats each path needs to reach dp's PSNR
//   sweep.csv          epsilon sweep: DPs, bytes, frame ms, PSNR and normal angle per path
//   sweep_dpq.csv      dpq error bounds sweep at one epsilon, rendered from the dpq stores
//   sweep.gp, sweep_time.png, sweep_bytes.png, sweep_dpq.png   the plots (gnuplot)
//   run.json, summary.md
// Progress goes to stderr.
Status run_paper(const PaperOptions& options);

} // namespace dp::bench
