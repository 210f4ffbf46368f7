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

TEST(PlaceMapSvgTest, AnEmptyOrNonFiniteMapStillDraws) {
  avs::v1::PlaceMap m;
  EXPECT_THAT(PlaceMapToSvg(m), HasSubstr("</svg>"));
  m.add_places()->mutable_pose()->set_x(std::nan(""));
  EXPECT_THAT(PlaceMapToSvg(m), HasSubstr("</svg>"));
}

}  // namespace
}  // namespace avs::offboard::world_model
