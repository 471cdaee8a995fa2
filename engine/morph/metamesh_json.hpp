// The metamesh stage's typed reports as JSON, for report.json (the engine's stages know nothing of
// JSON; the conversion sits here, at the edge).
#pragma once
#include <nlohmann/json.hpp>

#include "engine/metamesh/metamesh.hpp"
#include "engine/metamesh/overlay.hpp"
#include "engine/metamesh/simplify_two_ended.hpp"

namespace mm {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(OverlayReport, vertices, faces, source_vertices, target_vertices, crossings,
                                   coincident_vertices, vertices_on_edges, seconds_locate, seconds_trace,
                                   seconds_cells, seconds_total)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(TwoEndedReport, vertices_before, vertices, faces, collapses, refused_link,
                                   refused_sphere, refused_shape, refused_fold, refused_error,
                                   refused_intersection, passes, retries, max_error_source,
                                   max_error_target, seconds, seconds_choose, seconds_check, seconds_apply,
                                   seconds_requeue, seconds_grids)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(MetameshReport, vertices, faces, source_vertices, target_vertices, red_splits,
                                   green_splits, refused_splits, walked_points, depth, faces_over, error_rounds,
                                   error_splits, faces_over_tolerance, max_face_error, seconds_locate,
                                   seconds_refine, seconds_map, seconds_error, seconds_total)

}  // namespace mm
