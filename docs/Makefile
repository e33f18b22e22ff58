# The documentation site: `make -C docs html`, then open docs/_build/html/index.html.
# A fresh build every time (the old output removed, -E: every page read again, so the generated pages and the executed notebooks
# are the code's of now), and any warning fails it (-W --keep-going).  Uses the project's .venv when there is one.
SPHINXBUILD ?= $(if $(wildcard ../.venv/bin/sphinx-build),../.venv/bin/sphinx-build,sphinx-build)
SPHINXOPTS  ?= -E -W --keep-going
BUILDDIR    ?= _build

.PHONY: html linkcheck clean help

html:
	rm -rf $(BUILDDIR)/html $(BUILDDIR)/jupyter_execute
	$(SPHINXBUILD) -b html $(SPHINXOPTS) . $(BUILDDIR)/html
	@echo "The site: $(CURDIR)/$(BUILDDIR)/html/index.html"

# The site's own links (internal documents, labels, anchors); links to the web are not checked.
linkcheck:
	$(SPHINXBUILD) -b linkcheck $(SPHINXOPTS) . $(BUILDDIR)/linkcheck

clean:
	rm -rf $(BUILDDIR) _generated jupyter_execute

help:
	@echo "make html       build the site into $(BUILDDIR)/html (fresh, warnings are errors)"
	@echo "make linkcheck  check the site's internal links"
	@echo "make clean      remove the build and the generated pages"
