// What the semantic model needs to know about the place map (paper §VI-A; DESIGN.md §3
// steps 3 and 5): rooms and their places, the classifiers' soft evidence about each place's
// shape, size and appearance, which rooms are adjacent, the placeholders on the frontier with
// their door and open-space probabilities, and per room and object label what has been
// detected and how much of the room has been searched. Plain values, no behaviour; the model
// validates them (ChainGraphModel::Update).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace avs::offboard::semantics {

// Soft evidence for one place: the classifiers' normalised confidences (§VI-B, "confidences
// are accumulated across all views acquired within a place ... and then normalized"), one
// entry per class of the knowledge's shape / size / appearance classes, in that order. An
// empty vector means "not observed". Entries are finite and >= 0, not all 0; they are used as
// virtual evidence (a likelihood over the classes) and need not sum to 1.
struct PlaceEvidence {
  int64_t place_id = 0;
  std::vector<double> shape;
  std::vector<double> size;
  std::vector<double> appearance;
  friend bool operator==(const PlaceEvidence&, const PlaceEvidence&) = default;
};

// What is known about one object label in one room: how many objects of the label were
// detected in the searched part (O_r, eq. 1) and which fraction of the room has been searched
// for it (beta in [0, 1], eq. 1 and 2). A label not listed has 0 detections and beta = 0.
struct ObjectObservation {
  std::string label;
  int detections = 0;
  double searched_fraction = 0.0;
  friend bool operator==(const ObjectObservation&, const ObjectObservation&) = default;
};

struct RoomDescription {
  int64_t id = 0;
  std::vector<PlaceEvidence> places;
  std::vector<ObjectObservation> objects;
  friend bool operator==(const RoomDescription&, const RoomDescription&) = default;
};

// A placeholder on the boundary of explored space (§VI-A), in room `room_id`.
struct PlaceholderDescription {
  int64_t id = 0;
  int64_t room_id = 0;
  double door_probability = 0.0;        // p(d): a doorway behind it, from the door detector
  double open_space_probability = 0.0;  // p(h): it leads on to more open space (laser)
  friend bool operator==(const PlaceholderDescription&, const PlaceholderDescription&) = default;
};

struct PlaceMapDescription {
  std::vector<RoomDescription> rooms;
  // Pairs of adjacent rooms (a door or path between them). Unordered; a pair listed twice
  // (two doors) is one connection.
  std::vector<std::pair<int64_t, int64_t>> adjacency;
  std::vector<PlaceholderDescription> placeholders;
};

}  // namespace avs::offboard::semantics
