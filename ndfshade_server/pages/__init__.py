"""What the HTML pages are built from: templates, oEmbed answers, gallery cursors, the examples, Swagger UI."""
