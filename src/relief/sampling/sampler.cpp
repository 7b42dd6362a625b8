#include "relief/sampling/sampler.h"

#include "relief/error.h"

namespace relief {

SamplerKind parse_sampler_kind(const std::string& text) {
  if (text == "independent") return SamplerKind::Independent;
  if (text == "sobol") return SamplerKind::Sobol;
  throw Error("--sampler: unknown sampler '" + text + "' (known: independent, sobol)");
}

const char* sampler_kind_name(SamplerKind kind) {
  switch (kind) {
    case SamplerKind::Independent: return "independent";
    case SamplerKind::Sobol: return "sobol";
  }
  return "?";
}

}  // namespace relief
