// The notation of a compiled score's key poses, for the rehearsal page's stave and words
// (GET /api/scores/{id}/notation, format arabesque.notation/1 in server/http/openapi.json).
//
// Contract:
//  - One entry per key pose of every dancer, in the dancers' and the key poses' order of
//    Compiled::keys (so entry k of a dancer is the motion's key k and the hello's key_times[k]).
//  - Each key pose carries the signs in force after the format's persistence (bmn-text.md §9),
//    not only the ones its frame writes: for every extremity its stave point (height 1..6,
//    width, front/level/behind), the line of the statement that placed it and how it was placed
//    ("sign": an extremity sign; "arms": a named arm position, whose point is the preset's
//    target for that position; "feet": a named feet position, whose point is read back from the
//    solved pose: the ankle's height on the dancer's stave, its width as a fraction of the leg's
//    lateral reach, its depth against the hips' plane); the bends in force; support and contact.
//  - `lines` are the frame's own statements as written (trimmed, comments removed), with their
//    line numbers; a frame that only holds the previous pose has none.
//  - `words` is the pose in plain ballet words ("fifth en haut, feet in fifth, right foot front,
//    head inclined right"), for a dancer who does not read Benesh.
//  - Each key pose also carries the head and the body (torso) in force ("tilt", "turn", "bend":
//    signed fractions of the joint's range, + left, + left, + forward; all 0 = square; "line" of
//    the statement that set them, 0 = the start's square) and where the dancer stands: "location"
//    {x, z} in stage metres (+X the dancer's left facing front, +Z towards the audience) and the
//    stage direction faced ("front", "front-right", ... "front-left").
//  - Each dancer carries "volume" {min, max, head_y}: the box around all its joints over the
//    whole score and the head joint's highest point (server/scores/volume.hpp), the space the
//    page frames by default.
//  - Pure: no I/O; the same inputs give the same bytes.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "engine/motion/motion.hpp"
#include "engine/rules/pose_spec.hpp"
#include "engine/rules/solver.hpp"
#include "engine/score/ast.hpp"
#include "engine/skeleton/skeleton.hpp"
#include "server/scores/volume.hpp"

namespace server::scores {

// The pose of one key frame in plain ballet words; arm positions by the names of `style`.
std::string pose_words(const engine::rules::PoseSpec& spec, engine::score::Style style);

// arabesque.notation/1 as JSON text. `text` is the score's source (for the statements' lines);
// `motion` is the score compiled (its skeleton, timing and every dancer's motion); `keys` are the
// solved key poses of every dancer (Compiled::keys); `volumes` each dancer's volume
// (Compiled::volumes, volume.hpp).
std::string notation_json(const engine::score::Score& score, std::string_view text,
                          const engine::motion::Motion& motion,
                          const std::vector<std::vector<engine::rules::KeyPoseAt>>& keys,
                          const std::vector<Volume>& volumes);

}  // namespace server::scores
