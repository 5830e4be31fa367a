// Entry point of the app; the interface lives in src/ui, the rendering in src/render.
document.getElementById('app')!.textContent = 'Berann';
