// Small-body flight modes (paper Sec. II.H, Table 4); see the header for the choices.
#include "sim/small_body/mode_table.hpp"

#include <stdexcept>
#include <string>

namespace corvus::sim::small_body {
namespace {

bool flown(Table4Entry entry, Table4Mode column) {
  return table4_as_flown[static_cast<int>(entry)].on[static_cast<int>(column)];
}

// The configuration of a Table 4 column, read from table4_as_flown.
ModeConfiguration from_table4(Table4Mode column) {
  ModeConfiguration c;
  if (flown(Table4Entry::sun_pointing_task, column)) c.pointing = PointingReference::sun;
  if (flown(Table4Entry::earth_pointing_task, column)) c.pointing = PointingReference::earth;
  if (flown(Table4Entry::location_pointing_task, column)) c.pointing = PointingReference::target;
  if (flown(Table4Entry::map_pointing_task, column)) c.pointing = PointingReference::asteroid;
  c.mrp_control = flown(Table4Entry::mrp_control_task, column);
  c.waypoint_control = flown(Table4Entry::waypoint_control_task, column);
  c.mapping_task = flown(Table4Entry::mapping_task, column);
  c.imager_power = flown(Table4Entry::imager_power_model, column);
  c.imager_data = flown(Table4Entry::imager_data_model, column);
  c.mapping_power = flown(Table4Entry::mapping_power_model, column);
  c.mapping_data = flown(Table4Entry::mapping_data_model, column);
  c.transmitter_power = flown(Table4Entry::transmitter_power_model, column);
  c.transmitter_data = flown(Table4Entry::transmitter_data_model, column);
  return c;
}

}  // namespace

std::string_view pointing_reference_name(PointingReference pointing) {
  switch (pointing) {
    case PointingReference::sun:
      return "sun";
    case PointingReference::earth:
      return "earth";
    case PointingReference::target:
      return "target";
    case PointingReference::asteroid:
      return "asteroid";
  }
  return "unknown";
}

std::optional<Table4Mode> ModeConfiguration::table4_column() const {
  switch (action) {
    case SmallBodyAction::charge:
      return Table4Mode::charge;
    case SmallBodyAction::map:
      return Table4Mode::map;
    case SmallBodyAction::image:
      return Table4Mode::image;
    case SmallBodyAction::downlink:
      return Table4Mode::downlink;
    case SmallBodyAction::navigation_update:
      return std::nullopt;
    default:
      return Table4Mode::waypoint_change;  // actions 1–8
  }
}

std::optional<SmallBodyAction> small_body_action(int index) {
  if (index < 0 || index >= small_body_action_count) return std::nullopt;
  return static_cast<SmallBodyAction>(index);
}

std::string_view small_body_action_name(SmallBodyAction action) {
  switch (action) {
    case SmallBodyAction::charge:
      return "charge";
    case SmallBodyAction::map:
      return "map";
    case SmallBodyAction::downlink:
      return "downlink";
    case SmallBodyAction::image:
      return "image";
    case SmallBodyAction::navigation_update:
      return "navigation_update";
    default:
      break;
  }
  const int move = static_cast<int>(action) - static_cast<int>(SmallBodyAction::waypoint_a);
  if (move >= 0 && move < static_cast<int>(all_waypoint_moves.size()))
    return waypoint_move_name(all_waypoint_moves[move]);
  throw std::out_of_range("small_body action " + std::to_string(static_cast<int>(action)));
}

ModeConfiguration mode_configuration(SmallBodyAction action) {
  const int index = static_cast<int>(action);
  if (index < 0 || index >= small_body_action_count)
    throw std::out_of_range("small_body action " + std::to_string(index) + " not in 0.." +
                            std::to_string(small_body_action_count - 1));
  ModeConfiguration c;
  if (action == SmallBodyAction::navigation_update) {
    // Not in Table 4 (see the header): imager at the asteroid, measurements on, nothing else.
    c.pointing = PointingReference::asteroid;
    c.navigation_measurements = true;
    c.duration_s = navigation_mode_duration_s;
  } else {
    c.action = action;  // table4_column() reads it
    c = from_table4(*c.table4_column());
    if (action == SmallBodyAction::map) c.duration_s = map_mode_duration_s;
  }
  c.action = action;
  c.name = small_body_action_name(action);
  if (index >= static_cast<int>(SmallBodyAction::waypoint_a) &&
      index <= static_cast<int>(SmallBodyAction::waypoint_h))
    c.waypoint_move = all_waypoint_moves[index - static_cast<int>(SmallBodyAction::waypoint_a)];
  return c;
}

ModeConfiguration mode_configuration(int action) {
  const std::optional<SmallBodyAction> a = small_body_action(action);
  if (!a)
    throw std::out_of_range("small_body action " + std::to_string(action) + " not in 0.." +
                            std::to_string(small_body_action_count - 1));
  return mode_configuration(*a);
}

}  // namespace corvus::sim::small_body
