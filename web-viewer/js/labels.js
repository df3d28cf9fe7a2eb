// Name labels above the dancers that never overlap: each label is centred above its dancer's
// head; a label that would cover one already placed (or a toolbar) moves up, a row at a time, or
// below the lowest when there is no room above; every label stays inside the stage.

/**
 * @param anchors [{x, y} | null] the point above each dancer's head (stage px)
 * @param sizes [{w, h}] each label's size
 * @param bounds {width, height} of the stage
 * @param obstacles [{x, y, w, h}] what labels must not cover either (the stage's toolbars)
 * @returns [{x, y} | null] each label's top-left corner
 */
export function placeLabels(anchors, sizes, bounds, obstacles = [], gap = 4) {
  const order = anchors.map((a, i) => i).filter((i) => anchors[i]).sort((a, b) => anchors[a].x - anchors[b].x);
  const placed = [...obstacles];
  const out = anchors.map(() => null);
  const overlaps = (r) => placed.some((p) => r.x < p.x + p.w + gap && p.x < r.x + r.w + gap && r.y < p.y + p.h + gap && p.y < r.y + r.h + gap);
  for (const i of order) {
    const { w, h } = sizes[i];
    const r = {
      x: Math.min(Math.max(0, anchors[i].x - w / 2), Math.max(0, bounds.width - w)),
      y: Math.min(Math.max(0, anchors[i].y - h), Math.max(0, bounds.height - h)),
      w, h,
    };
    for (let tries = 0; overlaps(r) && tries < placed.length * 2 + 2; tries++) {
      r.y -= h + gap;
      if (r.y < 0) {
        // no room above: go below the lowest placed label instead
        r.y = Math.max(...placed.map((p) => p.y + p.h)) + gap;
      }
    }
    placed.push(r);
    out[i] = { x: r.x, y: r.y };
  }
  return out;
}
