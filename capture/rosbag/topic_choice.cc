#include "capture/rosbag/topic_choice.h"

#include <algorithm>

#include "core/error.h"

namespace org {
namespace {

std::string Join(const std::vector<std::string>& items, const std::string& separator) {
  std::string text;
  for (const std::string& s : items) text += (text.empty() ? "" : separator) + s;
  return text;
}

std::string Describe(const rosbag_io::TopicInfo& t) {
  return t.name + " (" + t.type + ", " + std::to_string(t.messages) + " messages)";
}

}  // namespace

std::string ChooseTopic(const rosbag_io::BagSummary& bag, const std::string& given,
                        const std::vector<std::string>& types, const std::string& what, const std::string& flag) {
  auto accepted = [&](const rosbag_io::TopicInfo& t) {
    return std::find(types.begin(), types.end(), t.type) != types.end();
  };
  const std::string bag_name = bag.path.string();
  if (!given.empty()) {
    const rosbag_io::TopicInfo* t = bag.Find(given);
    if (t == nullptr) {
      std::vector<std::string> all;
      for (const rosbag_io::TopicInfo& i : bag.topics) all.push_back(Describe(i));
      throw UsageError(bag_name + ": no topic " + given + " (" + flag + "); its topics: " +
                       (all.empty() ? "none" : Join(all, ", ")));
    }
    if (!accepted(*t)) {
      throw UsageError(bag_name + ": topic " + given + " is a " + t->type + ", the " + what + " topic must be a " +
                       Join(types, " or "));
    }
    if (t->messages == 0) throw UsageError(bag_name + ": topic " + given + " has no messages");
    return given;
  }
  std::vector<const rosbag_io::TopicInfo*> candidates;
  for (const rosbag_io::TopicInfo& t : bag.topics) {
    if (accepted(t) && t.messages > 0) candidates.push_back(&t);
  }
  if (candidates.size() == 1) return candidates.front()->name;
  if (candidates.empty()) {
    throw UsageError(bag_name + ": no " + what + " topic (" + Join(types, " or ") + ") with messages in the bag");
  }
  std::string list;
  for (const rosbag_io::TopicInfo* t : candidates) list += "\n  " + Describe(*t);
  throw UsageError(bag_name + ": " + std::to_string(candidates.size()) + " " + what + " topics; name one with " + flag +
                   ":" + list);
}

}  // namespace org
