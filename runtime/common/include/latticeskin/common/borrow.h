// Shared assets the caller owns. Instances, pools and assets hold what they share (a
// CharacterAsset, an anim::Model) through std::shared_ptr<const T>, so that by default the last
// user frees it. An engine that manages asset lifetimes itself passes borrow(asset) instead: a
// pointer to the caller's object with no owner, so no control block is allocated, no reference
// count is touched (no atomic traffic between threads updating instances of one asset), and
// nothing is freed by the library. The caller keeps the object alive, unmoved, for as long as
// anything made from it exists.
#pragma once

#include <memory>

namespace latticeskin {

template <class T>
std::shared_ptr<const T> borrow(const T& object) {
    // The aliasing constructor with an empty owner: use_count() stays 0.
    return std::shared_ptr<const T>(std::shared_ptr<const T>(), &object);
}

}  // namespace latticeskin
