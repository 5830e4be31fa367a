/**
 * Damaged records in the browser's storage (docs/storage.md): the Projects dialog still lists every project, shows a
 * damaged record as damaged with only Delete, and deleting it works like any other.
 */
import { test, expect } from '@playwright/test';
import { flush, openProjectsApp } from './projects-helpers';
import { command } from './app-helpers';

test('the Projects dialog lists damaged records as damaged, with Delete, beside the good ones', async ({ page }) => {
  await openProjectsApp(page);
  await flush(page);
  // Records as another program or a damaged disk might leave them: no project text; no name, date nor text.
  await page.evaluate(() => new Promise<void>((resolve, reject) => {
    const req = indexedDB.open('berann');
    req.onerror = () => reject(req.error);
    req.onsuccess = () => {
      const tx = req.result.transaction('projects', 'readwrite');
      tx.objectStore('projects').put({ id: 'broken', name: 'Broken valley', updated: Date.now() });
      tx.objectStore('projects').put({ id: 'bare' });
      tx.oncomplete = () => { req.result.close(); resolve(); };
      tx.onerror = () => reject(tx.error);
    };
  }));

  await command(page, 'File', 'Projects');
  const dialog = page.getByRole('dialog', { name: 'Projects' });
  const rows = dialog.locator('li.project-row');
  await expect(rows).toHaveCount(3);
  const good = rows.filter({ hasNotText: 'damaged' });
  await expect(good).toHaveCount(1);
  await expect(good.getByRole('button', { name: 'Open', exact: true })).toBeVisible();

  const broken = dialog.getByRole('listitem', { name: 'Broken valley' });
  await expect(broken).toContainText('Broken valley (damaged)');
  await expect(broken).toContainText('its project text is missing');
  await expect(broken.getByRole('button')).toHaveText(['Delete']);
  await expect(dialog.getByRole('listitem', { name: 'Unnamed project' })).toContainText('date unknown');

  await broken.getByRole('button', { name: 'Delete', exact: true }).click();
  await dialog.getByRole('button', { name: 'Delete project' }).click();
  await expect(rows).toHaveCount(2);
  await expect(page.getByRole('status').filter({ hasText: 'Deleted Broken valley.' })).toBeVisible();
});
