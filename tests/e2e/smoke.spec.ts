import { test, expect } from '@playwright/test';

test('the built app loads', async ({ page }) => {
  await page.goto('/');
  await expect(page).toHaveTitle(/Berann/);
});
