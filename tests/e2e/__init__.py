"""Browser tests of the web pendant (headless Chromium + Playwright)."""
