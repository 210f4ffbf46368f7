#include "offboard/world_model/place_map_svg.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace avs::offboard::world_model {
namespace {

using ::testing::HasSubstr;

avs::v1::PlaceMap TwoRooms() {
  avs::v1::PlaceMap m;
  for (int i = 0; i < 3; ++i) {
    auto* p = m.add_places();
    p->set_id(i + 1);
    p->mutable_pose()->set_x(i);
    p->set_room_id(i < 2 ? 1 : 3);
  }
  auto* path = m.add_paths();
  path->set_from_place_id(1);
  path->set_to_place_id(2);
  auto* corridor = m.add_rooms();
  corridor->set_id(1);
  auto* c = corridor->add_category();
  c->set_category("corridor");
  c->set_probability(0.7);
  c = corridor->add_category();
  c->set_category("office");
  c->set_probability(0.3);
  auto* kitchen = m.add_rooms();
  kitchen->set_id(3);
  c = kitchen->add_category();
  c->set_category("kitchen");
  c->set_probability(1.0);
  auto* h = m.add_placeholders();
  h->set_id(9);
  h->mutable_pose()->set_x(4);
  h->set_new_room_probability(0.6);
  c = h->add_new_room_category();
  c->set_category("kitchen");
  c->set_probability(0.6);
  auto* d = m.add_doors();
  d->set_id(1);
  d->mutable_pose()->set_x(1.5);
  d->set_probability(0.9);
  return m;
}

TEST(PlaceMapSvgTest, PiesPinsDoorsAndALegend) {
  const std::string svg = PlaceMapToSvg(TwoRooms());
  EXPECT_THAT(svg, HasSubstr("<svg xmlns=\"http://www.w3.org/2000/svg\""));
  EXPECT_THAT(svg, HasSubstr("</svg>"));
  // The paper's colours: corridor green, kitchen red, office blue.
  EXPECT_THAT(svg, HasSubstr("#3a9d3a"));
  EXPECT_THAT(svg, HasSubstr("#d62728"));
  EXPECT_THAT(svg, HasSubstr("#1f5fbf"));
  // A 70/30 pie: two wedges for each corridor place; the kitchen place is a full disk.
  size_t wedges = 0;
  for (size_t at = svg.find("<path"); at != std::string::npos; at = svg.find("<path", at + 1)) ++wedges;
  EXPECT_EQ(wedges, 2u * 2u + 2u) << "corridor places 2x2 wedges, placeholder: kitchen + no-new-room";
  EXPECT_THAT(svg, HasSubstr("placeholder 9: p(door) 0.00, p(open) 0.00, p(new room) 0.60"));
  EXPECT_THAT(svg, HasSubstr("door 1, 0.00 m, p(door) 0.90"));
  EXPECT_THAT(svg, HasSubstr(">kitchen</text>"));
}

// Fig. 11: the floor plan from the occupancy grid under the path and the places.
TEST(PlaceMapSvgTest, TheRobotPathOverTheOccupancyGrid) {
  avs::v1::PlaceMap m = TwoRooms();
  for (double x : {0.0, 1.0, 2.5}) {
    auto* q = m.add_robot_path();
    q->set_x(x);
    q->set_y(0.5);
  }
  avs::v1::OccupancyGrid grid;
  grid.set_resolution_m(0.5);
  grid.set_width(4);
  grid.set_height(2);
  grid.mutable_origin()->set_x(-1.0);
  grid.mutable_origin()->set_y(-1.0);
  // Bottom row: free, free, occupied, unknown; top row: all unknown.
  grid.set_cells(std::string{'\0', '\0', static_cast<char>(100), static_cast<char>(255),
                             static_cast<char>(255), static_cast<char>(255), static_cast<char>(255),
                             static_cast<char>(255)});
  SvgOptions options;
  options.pixels_per_m = 10;
  options.margin_m = 1.0;
  const std::string svg = PlaceMapToSvg(m, options, &grid);
  // Extent: x from -1 (grid) - 1 margin = -2 to 4 (placeholder) + 1 = 5; y from -1 - 1 = -2 to
  // 0.5 (path) + 1 = 1.5, plus the 24 px legend. Map (x, y) → ((x + 2) * 10, (1.5 - y) * 10 + 24).
  EXPECT_THAT(svg, HasSubstr("width=\"225\" height=\"59\"")) << "the legend (corridor, kitchen, office) is wider";
  // One run of two free cells (x -1..0, y -1..-0.5) and one occupied cell; no unknown drawn.
  EXPECT_THAT(svg, HasSubstr("<rect x=\"10.0\" y=\"44.0\" width=\"10.0\" height=\"5.0\" fill=\"#eeeeee\"/>"));
  EXPECT_THAT(svg, HasSubstr("<rect x=\"20.0\" y=\"44.0\" width=\"5.0\" height=\"5.0\" fill=\"#222222\"/>"));
  size_t cells = 0;
  for (size_t at = svg.find("fill=\"#eeeeee\"/>"); at != std::string::npos; at = svg.find("fill=\"#eeeeee\"/>", at + 1)) {
    ++cells;
  }
  EXPECT_EQ(cells, 1u);
  EXPECT_THAT(svg, HasSubstr("<polyline points=\"20.0,34.0 30.0,34.0 45.0,34.0 \""));
  EXPECT_THAT(svg, HasSubstr("robot path, 3 poses"));
  // Start and end markers at the path's ends; the places are drawn over the floor plan.
  EXPECT_THAT(svg, HasSubstr("<circle cx=\"20.0\" cy=\"34.0\" r=\"6\" fill=\"white\""));
  EXPECT_THAT(svg, HasSubstr("<circle cx=\"45.0\" cy=\"34.0\" r=\"6\" fill=\"black\""));
  EXPECT_LT(svg.find("#222222"), svg.find("place 1, room 1"));
  // A grid whose cells do not match its size is left out, not read past its end.
  grid.set_width(40);
  EXPECT_EQ(PlaceMapToSvg(m, options, &grid).find("#222222"), std::string::npos);
}

TEST(PlaceMapSvgTest, AnEmptyOrNonFiniteMapStillDraws) {
  avs::v1::PlaceMap m;
  EXPECT_THAT(PlaceMapToSvg(m), HasSubstr("</svg>"));
  m.add_places()->mutable_pose()->set_x(std::nan(""));
  EXPECT_THAT(PlaceMapToSvg(m), HasSubstr("</svg>"));
}

}  // namespace
}  // namespace avs::offboard::world_model
