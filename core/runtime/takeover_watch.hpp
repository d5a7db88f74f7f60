// Which participant's commands the plant applies (hot standby, docs/design.md §8): the exclusive
// ownership of doblab/command hands the loop from one controller to another; a change of the
// applying writer after the start-up has settled is a takeover. `Id` is the writer's identity
// (the DDS participant's GUID prefix in the node).
#pragma once

#include <cstdint>
#include <optional>

namespace doblab::runtime {

template <class Id>
class TakeoverWatch {
 public:
  // Before this many commands in a row from one writer the ownership is still settling.
  static constexpr std::int64_t kSettled = 10;

  // A command from `writer` was applied; true if that is a takeover.
  bool applied_from(const Id& writer) {
    const bool same = current_ && *current_ == writer;
    const bool takeover = current_ && !same && run_ >= kSettled;
    run_ = same ? run_ + 1 : 1;
    current_ = writer;
    return takeover;
  }

 private:
  std::optional<Id> current_;
  std::int64_t run_ = 0;
};

}  // namespace doblab::runtime
