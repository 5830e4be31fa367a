/** "Go to fold" (button and F): the folded patches of the terrain shown, framed one after another. */
import type { TerrainView } from '../render/contract';
import type { Store } from './store';

/** Which patch comes next; starts again from the largest when the number of patches changes. */
let foldVisit = { patches: 0, next: 0 };

/** "Go to fold": frames the folded patches one after another, largest first, and says which one is shown. */
export function goToFold(store: Store, view: TerrainView): void {
  const patches = view.foldPatches();
  if (patches.length === 0) { store.dispatch({ type: 'status', text: 'Nothing is folded.' }); return; }
  if (foldVisit.patches !== patches.length) foldVisit = { patches: patches.length, next: 0 };
  const i = foldVisit.next % patches.length;
  foldVisit.next = i + 1;
  const p = patches[i];
  view.lookAt(p.at, p.size);
  store.dispatch({ type: 'status', text: `Fold ${i + 1} of ${patches.length}: ${p.cells} folded cell${p.cells === 1 ? '' : 's'}.` });
}
