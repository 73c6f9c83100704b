#pragma once
// The headless run: preset -> engine -> files, no display needed. Ensemble
// members run in parallel threads; each finished member is written at once
// (DIR/members/seed<N>.json, atomically) and results.json is rewritten, so a
// killed run keeps what it finished and --resume completes the rest.
// --shard i/n runs every n-th member (for job arrays); --merge combines
// the member files of several output directories.
#include <string>
#include <vector>

#include "experiment.hpp"

namespace granbend {

// Exit codes of granbend-gui (documented in the README and --help).
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 1,          // bad command line
  kExitInputError = 2,     // bad preset or input file
  kExitNumericalBlowup = 3,
  kExitRuntimeError = 4,
};

struct HeadlessOptions {
  std::string preset_path;
  std::string out_dir = "granbend-out";
  bool quiet = false;
  long long seed_override = -1;  // >= 0 replaces the preset's ensemble by this one seed
  bool resume = false;
  int shard_index = 0, shard_count = 1;
  int threads = -1;              // -1: the preset's; 0: all cores
  int threads_per_member = 0;    // 0: the preset's threads_per_member
  // Frames: set by the executable when the build can render; when it is set
  // and the preset (or the command line) asks for frames, members run one at
  // a time (one GL context).
  std::function<FrameSink(const Preset&, const std::string& out_dir)> make_frame_sink;
  bool frames_on = false;               // --frames given
  bool vtk_on = false;                  // --vtk given
  std::uint64_t frames_every = 0;       // --frames N
  int frame_width = 0, frame_height = 0;  // --size WxH (0 = the preset's)
};

int run_headless(const HeadlessOptions& options);

// The member record in `text`, the file `path` (DIR/members/seed<N>.json), as run_member wrote
// it: an object whose seed is the file's, that assemble_results can read. Anything else (a file
// cut short, an editor's leftovers, another program's JSON) throws InputError naming the file,
// the JSON path and what was expected: --resume runs such a member again, --merge stops (exit 2).
nlohmann::json parse_member_record(const std::string& text, const std::string& path, const Preset& preset);

// Combines DIR/members/*.json of each input directory into out_dir/results.json.
int merge_results(const std::vector<std::string>& inputs, const std::string& out_dir, const std::string& preset_path);

}  // namespace granbend
