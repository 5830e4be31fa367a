/** A link to a project on a local file: the page asks for that file and checks it is the same (SHA-256). */
import { sha256Hex } from '../../core/sha256';
import { button, el } from './dom';

/** Resolves with the file's bytes once a file with the right SHA-256 is chosen, or null when the user cancels. */
export function askForLinkedFile(name: string, sha256: string): Promise<ArrayBuffer | null> {
  return new Promise((resolve) => {
    const input = el('input', { type: 'file', 'aria-label': 'Linked DEM file', hidden: '' });
    const choose = button(`Choose ${name}`, `Choose the file ${name} on this computer`);
    const cancel = button('Cancel');
    const problem = el('p', { role: 'alert', class: 'error' });
    const dialog = el('div', { class: 'dialog', role: 'dialog', 'aria-modal': 'true', 'aria-labelledby': 'link-file-title' },
      el('h2', { id: 'link-file-title', text: 'Choose the linked DEM' }),
      el('p', { text: `This link was made on the local file ${name}, which this browser does not hold. Choose that file to open the project; it is checked to be the same file.` }),
      problem, input, el('div', { class: 'row' }, choose, cancel));
    const overlay = el('div', { class: 'overlay' }, dialog);
    document.body.append(overlay);
    choose.focus();
    const done = (v: ArrayBuffer | null) => { overlay.remove(); resolve(v); };
    choose.addEventListener('click', () => input.click());
    cancel.addEventListener('click', () => done(null));
    input.addEventListener('change', async () => {
      const f = input.files?.[0];
      input.value = '';
      if (!f) return;
      const bytes = await f.arrayBuffer();
      if ((await sha256Hex(bytes)) !== sha256) {
        problem.textContent = `${f.name} is not the linked DEM ${name}: its contents differ (SHA-256). Choose the file the link was made with.`;
        return;
      }
      done(bytes);
    });
  });
}
