/**
 * Download PNG's options: the picture's exact size in pixels (width × height, filled from a "PNG size" preset — the
 * screen or a multiple of it — or typed), the DPI its file states, and "Include handles" (off: a clean picture of the
 * terrain, without the handles or the overlays). A field that cannot be used says so (aria-invalid and a message)
 * and Download PNG then makes nothing.
 */
import './png-options.css';
import { el } from '../projects/dom';
import { DEFAULT_DPI, MAX_DPI, MIN_DPI, isValidDpi } from './png-file';
import { MAX_PNG_SIDE, PNG_SCALES, pngSizeProblem, screenPngSize, type PngSize } from './png';

export interface PngChoice { size: PngSize; dpi: number; includeHandles: boolean }

export interface PngOptionsControls {
  /** The controls, for the menu or toolbar that holds Download PNG. */
  readonly element: HTMLElement;
  /** What to make, or why it cannot be made (in the user's words; the field is marked). */
  read(): PngChoice | { problem: string };
  dispose(): void;
}

const CUSTOM = 'custom';
const CM_PER_INCH = 2.54;

function numberField(label: string, props: Record<string, string>): HTMLInputElement {
  return el('input', { type: 'number', inputmode: 'numeric', 'aria-label': label, ...props });
}

/** The controls for the view in `container` (whose canvas gives the screen's size). */
export function createPngOptions(container: HTMLElement): PngOptionsControls {
  const preset = el('select', { 'aria-label': 'PNG size', title: 'Size of the PNG: the view on screen, a multiple of it, or the width and height typed below' });
  for (const k of PNG_SCALES) preset.append(el('option', { value: String(k), text: k === 1 ? 'Screen size' : `${k}× screen` }));
  preset.append(el('option', { value: CUSTOM, text: 'Custom size' }));
  const limits = { min: '1', max: String(MAX_PNG_SIDE), step: '1' };
  const width = numberField('PNG width', { ...limits, title: 'Width of the PNG in pixels' });
  const height = numberField('PNG height', { ...limits, title: 'Height of the PNG in pixels' });
  const dpi = numberField('PNG DPI', { min: String(MIN_DPI), max: String(MAX_DPI), step: 'any', value: String(DEFAULT_DPI), class: 'png-dpi',
    title: 'The print resolution written into the PNG (dots per inch): a layout program places the picture at width ÷ DPI inches' });
  const handles = el('input', { type: 'checkbox' });
  const printSize = el('div', { class: 'png-print-size', 'aria-live': 'polite' });
  const problemBox = el('div', { class: 'png-problem', id: 'png-problem' });
  const element = el('div', { class: 'png-options', role: 'group', 'aria-label': 'PNG options' },
    el('label', { class: 'menu-setting' }, 'PNG size', preset),
    el('div', { class: 'menu-setting' }, el('span', { text: 'Pixels' }), el('span', { class: 'png-size-fields' }, width, el('span', { 'aria-hidden': 'true', text: '×' }), height)),
    el('label', { class: 'menu-setting' }, 'DPI', dpi),
    printSize,
    el('label', { class: 'menu-setting', title: 'Draw the handles and the overlays shown (arrows, fold-over, contours) into the PNG, as on screen. Off: the terrain alone.' },
      'Include handles', handles),
    problemBox);

  /** The numbers typed, or NaN where a field is empty or not a number. */
  const typed = () => ({ size: { width: width.valueAsNumber, height: height.valueAsNumber }, dpi: dpi.valueAsNumber });

  /** Marks the fields that cannot be used, shows why, and the print size of what can; returns the problem. */
  const check = (): string | null => {
    const t = typed();
    const sizeProblem = pngSizeProblem(t.size);
    const dpiProblem = isValidDpi(t.dpi) ? null : `The DPI is a number from ${MIN_DPI} to ${MAX_DPI} (300 for print, 72 or 96 for the screen).`;
    const badWidth = sizeProblem !== null && !(Number.isInteger(t.size.width) && t.size.width >= 1 && t.size.width <= MAX_PNG_SIDE);
    const badHeight = sizeProblem !== null && !(Number.isInteger(t.size.height) && t.size.height >= 1 && t.size.height <= MAX_PNG_SIDE);
    // Too many pixels in all, though each side is possible: both fields are the problem.
    const both = sizeProblem !== null && !badWidth && !badHeight;
    mark(width, badWidth || both);
    mark(height, badHeight || both);
    mark(dpi, dpiProblem !== null);
    const problem = sizeProblem ?? dpiProblem;
    problemBox.textContent = problem ?? '';
    printSize.textContent = sizeProblem || dpiProblem ? '' : `Prints at ${cm(t.size.width, t.dpi)} × ${cm(t.size.height, t.dpi)} cm`;
    return problem;
  };
  const mark = (f: HTMLInputElement, bad: boolean) => {
    if (bad) { f.setAttribute('aria-invalid', 'true'); f.setAttribute('aria-describedby', problemBox.id); } else { f.removeAttribute('aria-invalid'); f.removeAttribute('aria-describedby'); }
  };

  /** A preset's size follows the screen; a custom size stays as typed. */
  const fill = () => {
    if (preset.value === CUSTOM) return;
    const screen = screenPngSize(container);
    if (!screen) return;
    const k = Number(preset.value);
    width.value = String(screen.width * k);
    height.value = String(screen.height * k);
    check();
  };
  preset.addEventListener('change', () => { fill(); check(); });
  for (const f of [width, height]) f.addEventListener('input', () => { preset.value = CUSTOM; check(); });
  dpi.addEventListener('input', check);
  // The canvas's width and height attributes change when the view is resized.
  const resized = new MutationObserver(fill);
  const observe = () => {
    const canvas = container.querySelector('canvas');
    if (canvas) resized.observe(canvas, { attributes: true, attributeFilter: ['width', 'height'] });
  };
  observe();
  fill();
  check();

  return {
    element,
    read() {
      fill();
      const problem = check();
      if (problem) return { problem };
      const t = typed();
      return { size: t.size, dpi: t.dpi, includeHandles: handles.checked };
    },
    dispose() { resized.disconnect(); element.remove(); },
  };
}

function cm(pixels: number, dpi: number): string {
  return ((pixels / dpi) * CM_PER_INCH).toFixed(1);
}
