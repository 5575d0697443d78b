// tspace: header-only tangent frames for normal mapping. The umbrella header (GLM only).
//   mesh.hpp        buffers in (pointer + count + stride), output streams, options, report
//   triangle.hpp    the per-triangle solve from the inverse UV matrix, degeneracy tests
//   basis.hpp       Gram-Schmidt, handedness, the fallback basis from N (Duff et al. 2017)
//   seams.hpp       wrap-around seam detection (used by the quality method)
//   accumulate.hpp  per-vertex accumulation, mirror-seam splitting; method quality
//   fast.hpp        method fast, 4- and 8-wide (simd.hpp: the SSE2/AVX2 lane helpers)
//   flat.hpp        method flat (per-face frames), 4-wide
//   mikktspace.hpp  MikkTSpace-identical per-corner frames, welded into vertices
//   generate.hpp    generate_tangents(): the method picked by Options::method
//   tbn.hpp         TBN matrix, world <-> tangent space, transforming frames by a model matrix
// The OBJ adapter (obj.hpp) is separate: it is the only header that needs tinyobjloader. So are glTF output
// (gltf.hpp, tinygltf), the normal-map encodings (encode.hpp) and output_file.hpp (their temporary files).
#pragma once

#include <tspace/config.hpp>
#include <tspace/mesh.hpp>
#include <tspace/triangle.hpp>
#include <tspace/basis.hpp>
#include <tspace/seams.hpp>
#include <tspace/accumulate.hpp>
#include <tspace/fast.hpp>
#include <tspace/flat.hpp>
#include <tspace/mikktspace.hpp>
#include <tspace/generate.hpp>
#include <tspace/tbn.hpp>
