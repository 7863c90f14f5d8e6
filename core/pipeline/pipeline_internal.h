#pragma once
// Helpers shared by the pipeline's source files (not part of its interface).

#include <map>
#include <vector>

#include "core/pipeline/pipeline.h"

namespace boresight::detail {

// The cloud of flight line `line_id`; throws Error when there is none.
const LineCloud& CloudOfLine(const std::vector<LineCloud>& clouds, int line_id);
// The planes by (line id, plane index).
std::map<PlaneRef, const DetectedPlane*> PlaneIndex(const std::vector<DetectedPlane>& planes);

}  // namespace boresight::detail
