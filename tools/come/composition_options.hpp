#pragma once
// The options of `come generate` that compose instead of generating single clips:
//   --timeline FILE.json [--trajectory PATH.json]
//                                               prompts over time (runtime/timeline_file.hpp),
//                                               the pelvis on the path's keyframes
//   --extend CLIP.npy --prompt P --seconds N    CLIP followed by N s of P
//   --from A.npy --to B.npy --prompt P --seconds N
//                                               N s of P between clip A and clip B
//   --redo CLIP.npy --span START:END --prompt P seconds START..END of CLIP made anew from P
// Clips are HumanML3D feature files (T x 263, as `come generate --out X.npy` writes); the kept
// frames come out exactly as given.
#include <optional>
#include <string>
#include <vector>

#include "come/args.hpp"
#include "runtime/composition_request.hpp"

namespace come::cli {

// The option names above, for the Args parser.
const std::vector<std::string>& compositionOptionNames();

// Nothing when none of the options is given; otherwise the request (sampling numbers left at
// their defaults), checked with validateComposition. UsageError names the option at fault.
std::optional<CompositionRequest> compositionRequest(const Args& args,
                                                     const std::vector<std::string>& prompts);

}  // namespace come::cli
