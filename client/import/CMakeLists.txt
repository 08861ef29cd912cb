# tessera::import — documents (PDF, SVG, XPS, ... through MuPDF) to display lists.
