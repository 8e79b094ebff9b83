// One frame on the page: the map frame of the server's frame naming.
//
// - The map frame: x east, y north, metres from the map's origin (its
//   bottom-left corner, or the ROS map's or chart's own origin); headings
//   counter-clockwise from east; courses as compass bearings, clockwise
//   from north. Every number the page shows or exports is in it.
// - The grid frame: what simulations and sessions speak on the wire (x
//   along the columns, y down the rows, metres from the top-left corner;
//   headings from +x towards +y). The page converts at its edge, here,
//   and sends the grid frame back to the server.
// - Cells: (column, row), as the server names them; the map is drawn in
//   cell units, row 0 at the top.

import { S } from "./state.js";

/** The words exports carry about the frame their positions are in. */
export const MAP_FRAME = "map: x east, y north, metres from the map's origin; headings counter-clockwise from east, courses clockwise from north";
export const GRID_FRAME = "grid: x along the columns, y down the rows, metres from the top-left corner (the API's simulation frame)";

const origin = () => (S.chart && S.chart.origin_m ? S.chart.origin_m : { x_m: 0, y_m: 0 });

/** Map-frame metres of a point in cell units (x along the columns, y down the rows). */
export function mapOfCell(p) {
  const o = origin();
  return { x_m: o.x_m + p.x * S.resolution, y_m: o.y_m + (S.height - p.y) * S.resolution };
}

/** The point in cell units of map-frame metres. */
export function cellOfMap(m) {
  const o = origin();
  return { x: (m.x_m - o.x_m) / S.resolution, y: S.height - (m.y_m - o.y_m) / S.resolution };
}

/** Map-frame metres of grid-frame metres (the wire's). */
export function mapOfGrid(x, y) {
  return mapOfCell({ x: x / S.resolution, y: y / S.resolution });
}

/** Grid-frame metres (the wire's) of a point in cell units. */
export const gridOfCell = (p) => ({ x: p.x * S.resolution, y: p.y * S.resolution });

/** A grid-frame heading or angular rate as the map frame has it (the frames mirror each other). */
export const mapAngle = (rad) => (rad === null || rad === undefined ? rad : rad === 0 ? 0 : -rad);

/** The compass bearing of a grid-frame vector, degrees clockwise from north (north up the map). */
export const bearingOfGrid = (v) => ((Math.atan2(v.x, -v.y) * 180) / Math.PI + 360) % 360;

/** The compass bearing of a grid-frame heading, degrees clockwise from north. */
export const bearingOfHeading = (rad) => bearingOfGrid({ x: Math.cos(rad), y: Math.sin(rad) });

/** A bearing as an operator reads it: three digits, and the nearest point of the compass. */
export function bearingText(deg) {
  const d = Math.round(deg) % 360;
  const points = ["N", "NE", "E", "SE", "S", "SW", "W", "NW"];
  return `${String(d).padStart(3, "0")}° ${points[Math.round(d / 45) % 8]}`;
}

/** A trajectory sample of the wire in the map frame. */
export function mapSample(p) {
  const m = mapOfGrid(p.x_m, p.y_m);
  return {
    ...p, x_m: m.x_m, y_m: m.y_m,
    heading_rad: mapAngle(p.heading_rad), planned_heading_rad: mapAngle(p.planned_heading_rad),
    yaw_rate_radps: mapAngle(p.yaw_rate_radps), commanded_yaw_rate_radps: mapAngle(p.commanded_yaw_rate_radps),
    course_deg: bearingOfHeading(p.heading_rad),
  };
}
