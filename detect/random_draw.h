#pragma once

// `count` elements of *from drawn uniformly at random without replacement
// (all of them, in random order, if there are fewer), each pick swapped with
// the last element and removed, so *from keeps what was not drawn: what the
// training samples (negatives) and the edge forest's patch locations both
// need. Deterministic for a given generator state.

#include <random>
#include <vector>

namespace org::detect {

template <typename T, typename Rng>
std::vector<T> DrawWithoutReplacement(std::vector<T>* from, int count, Rng& rng) {
  std::vector<T> drawn;
  for (int n = 0; n < count && !from->empty(); ++n) {
    std::uniform_int_distribution<size_t> pick(0, from->size() - 1);
    const size_t j = pick(rng);
    drawn.push_back((*from)[j]);
    (*from)[j] = from->back();
    from->pop_back();
  }
  return drawn;
}

}  // namespace org::detect
