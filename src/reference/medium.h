// The medium a profile was fitted to, read back from the profile's `source` (sss-fit writes it):
// what --profile-model integrates exactly and what the photon tracer walks through.
#pragma once

#include <string>

#include "scene/scene.h"
#include "sss/model.h"

namespace reference {

// A MaterialSpec for `model` ("dipole" or "multipole" evaluate the profile's medium with that
// model; a layer stack always uses the layered multipole). Throws sss::Error naming the object
// when the profile has no medium in its `source` (e.g. published Gaussians).
sss::MaterialSpec medium_of(const scene::Object& object, sss::ModelKind model);

}  // namespace reference
