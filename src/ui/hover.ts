/**
 * Which handle the pointer is over, in the panel or on the terrain: transient, not an edit, so it lives here and not
 * in the store (undo and the project never see it). The panel row and the glyph of that handle are highlighted.
 */
let hovered: string | null = null;
const listeners = new Set<(id: string | null) => void>();

export function hoveredHandle(): string | null {
  return hovered;
}

export function setHoveredHandle(id: string | null): void {
  if (id === hovered) return;
  hovered = id;
  for (const l of [...listeners]) l(id);
}

/** Calls `fn` whenever the hovered handle changes; returns the unsubscribe function. */
export function onHoveredHandle(fn: (id: string | null) => void): () => void {
  listeners.add(fn);
  return () => listeners.delete(fn);
}
