// The committed test clip clip.rgb: test clip 0 of the dataset the trained edge
// checkpoint was trained on (models/train_edge.sh: sqhoi-synth dataset --seed 1
// --train-per-action 250, so clip index 9000 = 250 x 36 actions, seed
// ClipSeed(1, 9000)); never trained on, the same clip sqhoi-demo shows by
// default. Rendered with
//   sqhoi-synth clip --config models/trained/edge/config.json --seed 4765135072952625270 --action 0 --rgb clip.rgb
// Raw RGB8 bytes, [frames][height][width][3].
#pragma once

namespace consumer {

inline constexpr int kClipFrames = 16;
inline constexpr int kClipHeight = 96;
inline constexpr int kClipWidth = 96;
inline constexpr int kClipTrueAction = 0;  // grab book

}  // namespace consumer
