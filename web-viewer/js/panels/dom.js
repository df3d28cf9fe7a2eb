// Small DOM helpers the panels share.
export const $ = (id) => document.getElementById(id);

/** addEventListener on element `id` for the room's lifetime. */
export function on(room, id, type, fn) {
  $(id).addEventListener(type, fn, room.listen);
}
