/**
 * Before a link's remote DEM is fetched, the page says who would be contacted and waits for "Load". A link's author
 * chooses the address, so without this a link could make the reader's browser contact any host (one on the
 * reader's own network included) and tell it the reader's IP address. Nothing is requested before "Load".
 */
import type { RemoteDemAddress } from '../../core/project/remote-dem';
import { button, el } from './dom';
import './remote-consent.css';

/** Resolves true when the user chooses Load, false on Cancel (or Escape). */
export function askToLoadRemoteDem(address: RemoteDemAddress): Promise<boolean> {
  return new Promise((resolve) => {
    const load = button('Load', `Fetch ${address.fileName} from ${address.host}`);
    const cancel = button('Cancel', 'Do not contact this host; keep the terrain shown');
    const host = el('strong', { text: address.host });
    const body = el('p', {},
      'This link\'s terrain is the file ', el('span', { class: 'file-name', text: address.fileName }), ' on ', host,
      '. Loading it makes your browser contact that host, which then learns your IP address. Nothing is fetched until you choose Load.');
    const parts: Node[] = [el('h2', { id: 'remote-dem-title', text: 'Load the linked DEM from another site?' }), body];
    if (address.intranet) {
      parts.push(el('p', {
        class: 'warning', id: 'remote-dem-intranet',
        text: `${address.host} is on your own computer or local network, not on the public web. A link made by someone else has no reason to point there; load only if you expect it.`,
      }));
    }
    parts.push(el('p', { class: 'address', text: address.url }), el('div', { class: 'row' }, load, cancel));
    const dialog = el('div', {
      class: 'dialog remote-dem-dialog', role: 'dialog', 'aria-modal': 'true', 'aria-labelledby': 'remote-dem-title', 'aria-describedby': address.intranet ? 'remote-dem-intranet' : undefined,
    }, ...parts);
    const overlay = el('div', { class: 'overlay' }, dialog);
    document.body.append(overlay);
    // Cancel is the default: Enter on an unread dialog must not contact the host.
    cancel.focus();
    const done = (v: boolean) => { overlay.remove(); resolve(v); };
    load.addEventListener('click', () => done(true));
    cancel.addEventListener('click', () => done(false));
    dialog.addEventListener('keydown', (e) => { if (e.key === 'Escape') { e.preventDefault(); done(false); } });
  });
}
