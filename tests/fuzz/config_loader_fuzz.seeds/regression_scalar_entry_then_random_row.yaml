scenarios:
  - just text
  - name: C-4
    category: C-4
    random_from: [C-7 back]
